"""Validation: a stiff joint makes the 9-DoF model reproduce a single-rigid-body 6-DoF model.

The reference below is written independently of ``airdrop_sim.model.kernel``: one rigid
body (canopy structure + enclosed air + payload locked to the canopy at a fixed relative
attitude), state ``(mass centre NED, its velocity NED, canopy quaternion, canopy body
rates)``, Newton-Euler about the combined mass centre G with a symmetric 6x6 generalised
mass matrix ``M_RB + T^T diag(I_F, I_M) T`` (the apparent mass of the canopy moved from its
centre M to G), and the Kirchhoff fluid terms written at G with generalised momentum.  It
shares with the kernel only the packed parameter vector and the canopy aerodynamic
coefficients (``kernel.canopy_air_loads``, a pure function of the air velocity at the
aero point); the rigid-body assembly, the mass properties, the line and payload drag, the
weights and the integrator are its own.

The 9-DoF model is then flown with a very stiff, near-critically damped joint in all three
axes from the same perturbed glide, and the trajectories of the combined mass centre and of
the attitude must agree, the more closely the stiffer the joint.
"""
from __future__ import annotations

import dataclasses
import math
import time

import numpy as np
import pytest

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.environment import isa_density_kgpm3
from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.kernel import canopy_air_loads
from airdrop_sim.model.params import Joint
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.rotations import quat_from_euler
from airdrop_sim.model.simulate import Plant

EYE = np.eye(3)


# --- small independent kinematics --------------------------------------------------------------

def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _dcm(q):
    """Body -> NED rotation of a scalar-first quaternion, via R = (w^2 - v.v) E + 2 v v^T + 2 w [v]x."""
    q = np.asarray(q, float) / np.linalg.norm(q)
    w, v = q[0], q[1:]
    return (w * w - v @ v) * EYE + 2.0 * np.outer(v, v) + 2.0 * w * _skew(v)


def _quat_derivative(q, omega_body):
    """dq/dt = 1/2 q (x) (0, omega) written as a 4x4 matrix on q."""
    p, q_, r = omega_body
    omega_mat = np.array([[0.0, -p, -q_, -r],
                          [p, 0.0, r, -q_],
                          [q_, -r, 0.0, p],
                          [r, q_, -p, 0.0]])
    return 0.5 * omega_mat @ q


def _attitude_error_rad(q_a, q_b):
    """Angle of the rotation taking attitude q_b to attitude q_a (from the DCMs)."""
    r = _dcm(q_a).T @ _dcm(q_b)
    return math.acos(max(-1.0, min(1.0, 0.5 * (np.trace(r) - 1.0))))


def _inertia_shift(mass, d):
    """Parallel-axis term m (|d|^2 E - d d^T)."""
    return mass * ((d @ d) * EYE - np.outer(d, d))


def _vec(p, at, n=3):
    return np.array(p[at:at + n], dtype=float)


# --- the 6-DoF rigid-body reference ------------------------------------------------------------

class RigidReference:
    """Canopy + enclosed air + payload as one rigid body.

    ``payload_to_canopy`` is the fixed rotation taking payload-frame vectors into the canopy
    frame (identity: the bodies aligned).  Vectors are in the canopy frame; ``*_j`` are
    measured from the confluence point J, everything else from the mass centre G.
    """

    def __init__(self, packed: np.ndarray, density_kgpm3: float,
                 payload_to_canopy: np.ndarray = EYE):
        p = np.asarray(packed, float)
        rho = float(density_kgpm3)
        self.p, self.rho = p, rho
        r_bc = np.asarray(payload_to_canopy, float)

        # Bodies: (mass, mass centre from J, inertia about own mass centre).
        m_s = p[pk.STRUCT_MASS_AT]
        c_s = _vec(p, pk.STRUCT_CG_AT)
        i_s = _vec(p, pk.STRUCT_INERTIA_AT, 9).reshape(3, 3)
        m_a = rho * p[pk.AIR_VOLUME_AT]
        c_a = _vec(p, pk.AIR_CENTROID_AT)
        i_a = rho * _vec(p, pk.AIR_INERTIA_PER_RHO_AT, 9).reshape(3, 3)
        m_b = p[pk.PAYLOAD_MASS_AT]
        c_b = r_bc @ _vec(p, pk.PAYLOAD_CG_AT)
        i_b = r_bc @ _vec(p, pk.PAYLOAD_INERTIA_AT, 9).reshape(3, 3) @ r_bc.T
        bodies = ((m_s, c_s, i_s), (m_a, c_a, i_a), (m_b, c_b, i_b))

        self.mass = sum(m for m, _, _ in bodies)
        self.cg_j = sum(m * c for m, c, _ in bodies) / self.mass
        self.inertia_g = sum(i + _inertia_shift(m, c - self.cg_j) for m, c, i in bodies)

        # Weight: structure and payload only (the enclosed air is weightless).
        self.weighed_mass = m_s + m_b
        self.weight_arm = (m_s * c_s + m_b * c_b) / self.weighed_mass - self.cg_j

        # Apparent mass, given at M as diag(I_F, I_M) on (v_M, omega); v_M = v_G - [s]x omega.
        s = _vec(p, pk.AM_CENTER_AT) - self.cg_j
        self.s_am = s
        i_f = np.diag(rho * _vec(p, pk.AM_TRANS_PER_RHO_AT))
        i_m = np.diag(rho * _vec(p, pk.AM_ROT_PER_RHO_AT))
        t = np.block([[EYE, -_skew(s)], [np.zeros((3, 3)), EYE]])
        self.m_added = t.T @ np.block([[i_f, np.zeros((3, 3))], [np.zeros((3, 3)), i_m]]) @ t
        m_rigid = np.block([[self.mass * EYE, np.zeros((3, 3))],
                            [np.zeros((3, 3)), self.inertia_g]])
        self.m_total = m_rigid + self.m_added
        self.m_total_inv = np.linalg.inv(self.m_total)
        self.munk = p[pk.MUNK_AT] > 0.5

        # Where the distributed loads act, from G.
        self.aero_arm = _vec(p, pk.AERO_POINT_AT) - self.cg_j
        self.payload_arm = c_b - self.cg_j
        e = _vec(p, pk.LINE_DIRECTION_AT)
        self.line_dir = e
        self.line_arms = [p[pk.LINE_STATIONS_AT + k] * e - self.cg_j for k in range(pk.LINE_POINTS)]
        self.line_cda = [p[pk.LINE_WEIGHTS_AT + k] for k in range(pk.LINE_POINTS)]
        self.payload_cda = p[pk.PAYLOAD_DRAG_AREA_AT]
        self.gravity = p[pk.GRAVITY_AT]

    # state: [r_G (NED) 0:3, v_G (NED) 3:6, q 6:10, omega (canopy FRD) 10:13]

    def state_from_joint(self, joint_pos, joint_vel, quat, omega) -> np.ndarray:
        r = _dcm(quat)
        omega = np.asarray(omega, float)
        return np.concatenate([np.asarray(joint_pos, float) + r @ self.cg_j,
                               np.asarray(joint_vel, float) + r @ np.cross(omega, self.cg_j),
                               np.asarray(quat, float) / np.linalg.norm(quat), omega])

    def loads(self, y, brakes, wind_ned):
        """External force and moment about G (canopy frame), without the fluid inertia."""
        r = _dcm(y[6:10])
        omega = y[10:13]
        v_in = r.T @ y[3:6]                      # inertial velocity of G
        v_air = v_in - r.T @ wind_ned            # velocity of G through the (uniform) air
        rho = self.rho
        # canopy: coefficients at the aero point
        f_a, m_a, *_ = canopy_air_loads(v_air + np.cross(omega, self.aero_arm), omega,
                                        brakes[0], brakes[1], rho, self.p)
        force = np.array(f_a, float)
        moment = np.array(m_a, float) + np.cross(self.aero_arm, f_a)
        # lines: slender cylinders, drag of the velocity component normal to them
        e = self.line_dir
        for arm, cda in zip(self.line_arms, self.line_cda):
            v = v_air + np.cross(omega, arm)
            v_n = v - (v @ e) * e
            f = -0.5 * rho * cda * np.linalg.norm(v_n) * v_n
            force += f
            moment += np.cross(arm, f)
        # payload drag at its mass centre
        v = v_air + np.cross(omega, self.payload_arm)
        f = -0.5 * rho * self.payload_cda * np.linalg.norm(v) * v
        force += f
        moment += np.cross(self.payload_arm, f)
        # weights of structure and payload
        w = self.weighed_mass * self.gravity * r.T[:, 2]
        force += w
        moment += np.cross(self.weight_arm, w)
        return force, moment, v_in, v_air

    def derivative(self, y, brakes, wind_ned=np.zeros(3)):
        r = _dcm(y[6:10])
        omega = y[10:13]
        force, moment, _, v_air = self.loads(y, brakes, wind_ned)
        # Kirchhoff at G: generalised fluid momentum (P, H_G) = M_A (v_air, omega);
        # tau_A = -(M_A d(nu)/dt + (omega x P, omega x H_G + v_air x P)), with
        # d(v_air)/dt|body = R^T a_G - omega x v_air for an air mass at rest in NED.
        nu = np.concatenate([v_air, omega])
        mom = self.m_added @ nu
        p_f, h_g = mom[:3], mom[3:]
        rhs = np.concatenate([force, moment - np.cross(omega, self.inertia_g @ omega)])
        rhs -= np.concatenate([np.cross(omega, p_f), np.cross(omega, h_g) + np.cross(v_air, p_f)])
        rhs += self.m_added[:, :3] @ np.cross(omega, v_air)
        if not self.munk:
            # The kernel leaves out the steady Munk moment -v_M x P (point independent).
            v_m = v_air + np.cross(omega, self.s_am)
            rhs[3:] += np.cross(v_m, p_f)
        acc = self.m_total_inv @ rhs             # (R^T a_G, d omega / dt)
        return np.concatenate([y[3:6], r @ acc[:3], _quat_derivative(y[6:10], omega), acc[3:]])

    def integrate(self, y0, brakes, duration_s, dt_s, sample_every_s, wind_ned=np.zeros(3)):
        """Classical RK4; returns sample times and states."""
        n = int(round(duration_s / dt_s))
        every = int(round(sample_every_s / dt_s))
        y = np.array(y0, float)
        ts, ys = [0.0], [y.copy()]
        for i in range(n):
            k1 = self.derivative(y, brakes, wind_ned)
            k2 = self.derivative(y + 0.5 * dt_s * k1, brakes, wind_ned)
            k3 = self.derivative(y + 0.5 * dt_s * k2, brakes, wind_ned)
            k4 = self.derivative(y + dt_s * k3, brakes, wind_ned)
            y = y + dt_s / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
            y[6:10] /= np.linalg.norm(y[6:10])
            if (i + 1) % every == 0:
                ts.append((i + 1) * dt_s)
                ys.append(y.copy())
        return np.array(ts), np.array(ys)
