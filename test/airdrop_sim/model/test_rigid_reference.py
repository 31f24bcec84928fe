"""Validation: a stiff joint makes the 9-DoF model reproduce a single rigid body (6-DoF).

The reference here is written independently of ``airdrop_sim.model.kernel``: one rigid
body -- canopy structure + enclosed air (weightless) + payload locked to the canopy at a
fixed relative attitude -- with state (mass centre G in NED, its inertial velocity in NED,
one quaternion, body rates in the canopy frame).  Newton-Euler about G with a symmetric
6x6 generalised mass matrix ``M_RB + T^T diag(I_F, I_M) T``: the apparent mass given at
its centre M on (v_M, omega) carried to G by v_M = v_G - [s]x omega, s = GM.  The fluid
terms are the Kirchhoff form at G on the generalised momentum (P, H_G) = M_A (v_air,
omega): -(omega x P, omega x H_G + v_air x P); the kernel leaves out the steady Munk
moment -v_M x P (point independent), so it is added back unless the Munk flag is set.
Shared with the kernel: only the packed parameter vector and the canopy aerodynamic
coefficients (``kernel.canopy_air_loads``, a pure function of the air velocity at the
aero point).  Mass properties, line drag (slender cylinders, transverse velocity at the
Gauss stations), payload drag, weights and the RK4 integrator are this file's own.

The 9-DoF model (compiled kernel) is flown with a very stiff, about critically damped
joint in all three axes from the same perturbed glide (trim speed and pitch, a roll /
pitch / yaw-rate kick, an asymmetric brake), at constant air density, and the mass
centre, its velocity and both attitudes must follow the reference; the error must fall
as 1/K when the stiffness K rises tenfold.  Measured (15 s gpdas, 10 s snowflake):

    preset     K [N m/rad]  position  velocity   attitude
    gpdas      1e5          0.27 m    2.8 cm/s   0.50 deg
    gpdas      1e6          3.2 cm    3.2 mm/s   0.060 deg
    gpdas      1e7          3.2 mm    0.33 mm/s  0.0061 deg
    snowflake  1e1          0.24 m    4.4 cm/s   1.40 deg
    snowflake  1e2          3.0 cm    5.6 mm/s   0.20 deg
    snowflake  1e3          3.1 mm    0.57 mm/s  0.020 deg
    gpdas, locked at the trim's relative pitch (+3.3 deg), payload cg off the z axis:
    gpdas      1e6          2.2 mm    0.45 mm/s  0.020 deg
    gpdas      1e7          0.22 mm   0.05 mm/s  0.0019 deg

The error is the joint's compliance, tau/K (the joint carries ~1e3 N m in gpdas), fed
through 15 s of flight; a tenfold stiffer joint gives a 9.7-10x smaller error, so what
is left of formulation differences at K -> infinity is below ~1e-5 m (gpdas at
K = 1e8, not run here: 0.32 mm, again 10x less).  Tolerances are
set at the stiffest K with a margin of 3-10x on the values above.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.kernel import canopy_air_loads
from airdrop_sim.model.params import Joint
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.simulate import Plant

EYE = np.eye(3)


# --- small independent kinematics --------------------------------------------------------------

def _skew(a):
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def _cross(a, b):
    """a x b (np.cross is slow on single 3-vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def _dcm(q):
    """Body -> NED rotation of a scalar-first quaternion: (w^2 - v.v) E + 2 v v^T + 2 w [v]x."""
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
        self.line_arms = [p[pk.LINE_STATIONS_AT + k] * e - self.cg_j
                          for k in range(pk.LINE_POINTS)]
        self.line_cda = [p[pk.LINE_WEIGHTS_AT + k] for k in range(pk.LINE_POINTS)]
        self.payload_cda = p[pk.PAYLOAD_DRAG_AREA_AT]
        self.gravity = p[pk.GRAVITY_AT]

    # state: [r_G (NED) 0:3, v_G (NED) 3:6, q 6:10, omega (canopy FRD) 10:13]

    def state_from_joint(self, joint_pos, joint_vel, quat, omega) -> np.ndarray:
        r = _dcm(quat)
        omega = np.asarray(omega, float)
        return np.concatenate([np.asarray(joint_pos, float) + r @ self.cg_j,
                               np.asarray(joint_vel, float) + r @ _cross(omega, self.cg_j),
                               np.asarray(quat, float) / np.linalg.norm(quat), omega])

    def loads(self, y, brakes, wind_ned):
        """External force and moment about G (canopy frame), without the fluid inertia."""
        r = _dcm(y[6:10])
        omega = y[10:13]
        v_in = r.T @ y[3:6]                      # inertial velocity of G
        v_air = v_in - r.T @ wind_ned            # velocity of G through the (uniform) air
        rho = self.rho
        # canopy: coefficients at the aero point
        f_a, m_a, *_ = canopy_air_loads(v_air + _cross(omega, self.aero_arm), omega,
                                        brakes[0], brakes[1], rho, self.p)
        force = np.array(f_a, float)
        moment = np.array(m_a, float) + _cross(self.aero_arm, f_a)
        # lines: slender cylinders, drag of the velocity component normal to them
        e = self.line_dir
        for arm, cda in zip(self.line_arms, self.line_cda):
            v = v_air + _cross(omega, arm)
            v_n = v - (v @ e) * e
            f = -0.5 * rho * cda * np.linalg.norm(v_n) * v_n
            force += f
            moment += _cross(arm, f)
        # payload drag at its mass centre
        v = v_air + _cross(omega, self.payload_arm)
        f = -0.5 * rho * self.payload_cda * np.linalg.norm(v) * v
        force += f
        moment += _cross(self.payload_arm, f)
        # weights of structure and payload
        w = self.weighed_mass * self.gravity * r.T[:, 2]
        force += w
        moment += _cross(self.weight_arm, w)
        return force, moment, v_in, v_air

    def derivative(self, y, brakes, wind_ned=None):
        wind_ned = np.zeros(3) if wind_ned is None else np.asarray(wind_ned, float)
        r = _dcm(y[6:10])
        omega = y[10:13]
        force, moment, _, v_air = self.loads(y, brakes, wind_ned)
        # Kirchhoff at G: generalised fluid momentum (P, H_G) = M_A (v_air, omega);
        # tau_A = -(M_A d(nu)/dt + (omega x P, omega x H_G + v_air x P)), with
        # d(v_air)/dt|body = R^T a_G - omega x v_air for an air mass at rest in NED.
        nu = np.concatenate([v_air, omega])
        mom = self.m_added @ nu
        p_f, h_g = mom[:3], mom[3:]
        rhs = np.concatenate([force, moment - _cross(omega, self.inertia_g @ omega)])
        rhs -= np.concatenate([_cross(omega, p_f), _cross(omega, h_g) + _cross(v_air, p_f)])
        rhs += self.m_added[:, :3] @ _cross(omega, v_air)
        if not self.munk:
            # The kernel leaves out the steady Munk moment -v_M x P (point independent).
            v_m = v_air + _cross(omega, self.s_am)
            rhs[3:] += _cross(v_m, p_f)
        acc = self.m_total_inv @ rhs             # (R^T a_G, d omega / dt)
        return np.concatenate([y[3:6], r @ acc[:3], _quat_derivative(y[6:10], omega), acc[3:]])

    def integrate(self, y0, brakes, duration_s, dt_s, sample_every_s, wind_ned=None):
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


# --- the 9-DoF model with a stiff joint ---------------------------------------------------------

def stiff_joint_params(params, stiffness_nm_per_rad: float, damping_ratio: float = 1.0):
    """``params`` with the same stiffness k in all three joint axes and damping
    c = 2 zeta sqrt(k J), J the payload's inertia about its own mass centre.

    The joint is free to translate, so the relative modes turn the payload about (nearly)
    its own mass centre: their effective inertia, k / omega^2 of the undamped modes, is
    146 / 156 / 253 kg m^2 (pitch / yaw / roll) for gpdas against 167 about the payload
    mass centre and 4170 about the joint.  Damping from the inertia about the joint would
    overdamp them ~5x and put a real root near -c/J_eff = -2800 1/s at k = 1e7, on the
    RK4 stability limit for a 1 ms step.
    """
    lx, ly, lz = params.payload.size_m
    m = params.payload.mass_kg
    j_centre = (m / 12.0 * (ly ** 2 + lz ** 2), m / 12.0 * (lx ** 2 + lz ** 2),
                m / 12.0 * (lx ** 2 + ly ** 2))
    k = float(stiffness_nm_per_rad)
    joint = Joint((k, k, k), tuple(2.0 * damping_ratio * math.sqrt(k * j) for j in j_centre))
    return dataclasses.replace(params, joint=joint)


def payload_in_canopy_axes(packed, payload_to_canopy):
    """Packed vector whose payload frame is the canopy-aligned one: the same box hanging at
    relative attitude ``payload_to_canopy`` while the kernel's spring (zero when the two
    quaternions are equal) holds it there."""
    p = np.array(packed, float)
    r = np.asarray(payload_to_canopy, float)
    p[pk.PAYLOAD_CG_AT:pk.PAYLOAD_CG_AT + 3] = r @ _vec(p, pk.PAYLOAD_CG_AT)
    inertia = _vec(p, pk.PAYLOAD_INERTIA_AT, 9).reshape(3, 3)
    p[pk.PAYLOAD_INERTIA_AT:pk.PAYLOAD_INERTIA_AT + 9] = (r @ inertia @ r.T).ravel()
    return p


def nine_dof_mass_centre(x, packed, rho):
    """Mass centre (NED) and its velocity of a 9-DoF state (structure + enclosed air + payload)."""
    p = packed
    rc, rb = _dcm(x[st.CANOPY_QUAT]), _dcm(x[st.PAYLOAD_QUAT])
    wc, wb = x[st.CANOPY_RATES_FRD], x[st.PAYLOAD_RATES_FRD]
    parts = ((p[pk.STRUCT_MASS_AT], rc, wc, _vec(p, pk.STRUCT_CG_AT)),
             (rho * p[pk.AIR_VOLUME_AT], rc, wc, _vec(p, pk.AIR_CENTROID_AT)),
             (p[pk.PAYLOAD_MASS_AT], rb, wb, _vec(p, pk.PAYLOAD_CG_AT)))
    mass = sum(m for m, *_ in parts)
    pos = x[st.JOINT_POSITION_NED] + sum(m * r @ c for m, r, _, c in parts) / mass
    vel = x[st.JOINT_VELOCITY_NED] + sum(m * r @ _cross(w, c) for m, r, w, c in parts) / mass
    return pos, vel


def fly_nine_dof(plant, x0, brakes, env, duration_s, dt_s, sample_every_s):
    """Compiled kernel, fixed step, constant controls and environment; sampled states."""
    n_chunks = int(round(duration_s / sample_every_s))
    per_chunk = int(round(sample_every_s / dt_s))
    u = np.asarray(brakes, float)
    x = np.array(x0, float)
    xs = [x.copy()]
    for _ in range(n_chunks):
        x = plant.kernel.rk4_steps(x, u, env, plant.packed, dt_s, per_chunk)
        assert np.all(np.isfinite(x)), '9-DoF state became non-finite'
        xs.append(x.copy())
    return np.array(xs)


# --- the comparison ------------------------------------------------------------------------------

ALTITUDE_M = 1000.0
NINE_DOF_STEP_S = 1e-3      # stiffest relative modes ~260 rad/s (gpdas 1e7), ~290 (snowflake 1e3)
REFERENCE_STEP_S = 5e-3     # the rigid body has no fast mode: 5 ms vs 1 ms differ by 4e-10 m
SAMPLE_S = 0.1

# Tolerances at the stiffest joint of each case.
POSITION_TOL_M = 0.015
VELOCITY_TOL_MPS = 0.003
ATTITUDE_TOL_DEG = 0.06
# A tenfold stiffer joint must cut every error at least this much (1/K compliance: ~10).
MIN_ERROR_RATIO = 5.0

CASES = {
    # preset, duration, stiffnesses (decades), rate kick (p, q, r), brakes, locked at trim pitch
    'gpdas': ('gpdas', 15.0, (1e5, 1e6, 1e7), (0.05, 0.08, 0.06), (0.10, 0.35), False),
    'snowflake': ('snowflake', 10.0, (1e1, 1e2, 1e3), (0.15, 0.24, 0.18), (0.10, 0.35), False),
    'gpdas_trim_pitch': ('gpdas', 15.0, (1e6, 1e7), (0.05, 0.08, 0.06), (0.10, 0.35), True),
}


def _relative_rotation(trim):
    """Payload -> canopy rotation of a trim state."""
    return _dcm(trim.state[st.CANOPY_QUAT]).T @ _dcm(trim.state[st.PAYLOAD_QUAT])


@dataclasses.dataclass
class Comparison:
    stiffness: tuple
    position_m: list
    velocity_mps: list
    attitude_deg: list
    joint_deflection_deg: list
    reference: RigidReference
    reference_start: np.ndarray
    x0: np.ndarray
    plants: list
    states: list


def _trajectory_errors(xs, ys, packed, rho):
    dp = dv = da = dj = 0.0
    for x, y in zip(xs, ys):
        pos, vel = nine_dof_mass_centre(x, packed, rho)
        dp = max(dp, np.linalg.norm(pos - y[0:3]))
        dv = max(dv, np.linalg.norm(vel - y[3:6]))
        da = max(da, _attitude_error_rad(x[st.CANOPY_QUAT], y[6:10]),
                 _attitude_error_rad(x[st.PAYLOAD_QUAT], y[6:10]))
        dj = max(dj, _attitude_error_rad(x[st.CANOPY_QUAT], x[st.PAYLOAD_QUAT]))
    return dp, dv, math.degrees(da), math.degrees(dj)


_CACHE: dict = {}


def _compare(case: str) -> Comparison:
    if case in _CACHE:
        return _CACHE[case]
    preset, duration, stiffnesses, kick, brakes, trim_pitch = CASES[case]
    base = load_params(preset)
    trim = trim_glide(Plant.build(base), ALTITUDE_M)
    rho = trim.density_kgpm3
    # Constant density in both models.  The enclosed air's mass is rho * volume, so with a
    # varying density G moves in the canopy frame (~4 mm over the 57 m of descent here), a
    # variable-mass effect the joint-state kernel and a G-state rigid body handle differently.
    env = st.make_env(rho)
    r_bc = _relative_rotation(trim) if trim_pitch else EYE
    q0 = trim.state[st.CANOPY_QUAT]
    x0 = st.make_state(trim.state[st.JOINT_POSITION_NED], trim.state[st.JOINT_VELOCITY_NED],
                       q0, q0, kick, kick)       # aligned: zero spring deflection
    reference = RigidReference(Plant.build(base).packed, rho, r_bc)
    y0 = reference.state_from_joint(x0[st.JOINT_POSITION_NED], x0[st.JOINT_VELOCITY_NED], q0, kick)
    _, ys = reference.integrate(y0, brakes, duration, REFERENCE_STEP_S, SAMPLE_S)
    out = Comparison(stiffnesses, [], [], [], [], reference, y0, x0, [], [])
    for k in stiffnesses:
        plant = Plant.build(stiff_joint_params(base, k))
        if trim_pitch:
            plant = dataclasses.replace(plant, packed=payload_in_canopy_axes(plant.packed, r_bc))
        xs = fly_nine_dof(plant, x0, brakes, env, duration, NINE_DOF_STEP_S, SAMPLE_S)
        assert len(xs) == len(ys)
        dp, dv, da, dj = _trajectory_errors(xs, ys, plant.packed, rho)
        out.position_m.append(dp)
        out.velocity_mps.append(dv)
        out.attitude_deg.append(da)
        out.joint_deflection_deg.append(dj)
        out.plants.append(plant)
        out.states.append(xs)
        print(f'{case} K={k:.0e}: position {dp * 100:.3f} cm, velocity {dv * 1000:.3f} mm/s, '
              f'attitude {da:.5f} deg, max joint deflection {dj:.5f} deg')
    _CACHE[case] = out
    return out


@pytest.mark.parametrize('preset', ['gpdas', 'snowflake'])
def test_reference_is_in_equilibrium_at_the_nine_dof_trim(preset):
    """Locked at the trim's relative attitude, the rigid body must sit still in the 9-DoF
    trim (free swivel: zero joint torque in pitch, so the rigid lock carries nothing)."""
    base = load_params(preset)
    trim = trim_glide(Plant.build(base), ALTITUDE_M)
    ref = RigidReference(Plant.build(base).packed, trim.density_kgpm3, _relative_rotation(trim))
    x = trim.state
    y = ref.state_from_joint(x[st.JOINT_POSITION_NED], x[st.JOINT_VELOCITY_NED],
                             x[st.CANOPY_QUAT], np.zeros(3))
    ydot = ref.derivative(y, (trim.brake_sym, trim.brake_sym))
    # Measured ~1e-15.  One percent less line drag in the reference shows as 2-3e-3 m/s^2
    # and 0.7-9e-3 rad/s^2 (gpdas, snowflake).
    assert np.max(np.abs(ydot[3:6])) < 1e-6
    assert np.max(np.abs(ydot[10:13])) < 1e-6


@pytest.mark.parametrize('case', list(CASES))
def test_stiff_joint_reproduces_rigid_reference(case):
    cmp = _compare(case)
    assert cmp.position_m[-1] < POSITION_TOL_M
    assert cmp.velocity_mps[-1] < VELOCITY_TOL_MPS
    assert cmp.attitude_deg[-1] < ATTITUDE_TOL_DEG


@pytest.mark.parametrize('case', list(CASES))
def test_agreement_improves_as_the_joint_stiffens(case):
    cmp = _compare(case)
    for errors in (cmp.position_m, cmp.velocity_mps, cmp.attitude_deg):
        for soft, stiff in zip(errors, errors[1:]):
            assert soft / stiff > MIN_ERROR_RATIO, (errors, cmp.stiffness)


def test_comparison_sees_a_small_model_difference():
    """Negative controls: the same comparison against a reference with the steady Munk
    moment that the kernel leaves out, or with 5 % more line drag, must fail."""
    cmp = _compare('gpdas')
    _, duration, _, _, brakes, _ = CASES['gpdas']
    plant, xs, rho = cmp.plants[-1], cmp.states[-1], cmp.reference.rho
    more_line_drag = np.array(cmp.reference.p)
    more_line_drag[pk.LINE_WEIGHTS_AT:pk.LINE_WEIGHTS_AT + pk.LINE_POINTS] *= 1.05
    with_munk = RigidReference(cmp.reference.p, rho)
    with_munk.munk = True
    for wrong in (with_munk, RigidReference(more_line_drag, rho)):
        _, ys = wrong.integrate(cmp.reference_start, brakes, duration, REFERENCE_STEP_S, SAMPLE_S)
        dp, dv, da, _ = _trajectory_errors(xs, ys, plant.packed, rho)
        assert dp > 5 * POSITION_TOL_M and dv > 5 * VELOCITY_TOL_MPS, (dp, dv, da)
