"""Linearisation of the 9-DoF model about a trim: the Jacobian of M^-1 f (seed 000 eq. 6).

The quaternion state is redundant, so the Jacobian is taken in 15 minimal coordinates
(position dropped; altitude and density held at the trim's):

    u, v, w            joint velocity in the canopy frame [m/s]
    p, q, r (canopy)   [rad/s]     roll, pitch, yaw (canopy)   [rad]
    p, q, r (payload)  [rad/s]     roll, pitch, yaw (payload)  [rad]

by central differences.  At a symmetric trim the system splits exactly into a
longitudinal channel (u, w, q, theta of both bodies) and a lateral-directional one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airdrop_sim.analysis.trim import Trim
from airdrop_sim.model import state as st
from airdrop_sim.model.kernel import quat_to_dcm
from airdrop_sim.model.rotations import euler_from_quat, euler_rates, quat_from_euler
from airdrop_sim.model.simulate import Plant

COORDINATES = ('u_mps', 'v_mps', 'w_mps',
               'canopy_p_radps', 'canopy_q_radps', 'canopy_r_radps',
               'canopy_roll_rad', 'canopy_pitch_rad', 'canopy_yaw_rad',
               'payload_p_radps', 'payload_q_radps', 'payload_r_radps',
               'payload_roll_rad', 'payload_pitch_rad', 'payload_yaw_rad')
_IDX = {name: i for i, name in enumerate(COORDINATES)}
LONGITUDINAL = tuple(_IDX[n] for n in ('u_mps', 'w_mps', 'canopy_q_radps', 'canopy_pitch_rad',
                                        'payload_q_radps', 'payload_pitch_rad'))
LATERAL = tuple(_IDX[n] for n in ('v_mps', 'canopy_p_radps', 'canopy_r_radps',
                                   'canopy_roll_rad', 'canopy_yaw_rad', 'payload_p_radps',
                                   'payload_r_radps', 'payload_roll_rad', 'payload_yaw_rad'))


def to_minimal(x: np.ndarray) -> np.ndarray:
    rc = quat_to_dcm(x[st.CANOPY_QUAT])
    z = np.empty(15)
    z[0:3] = rc.T @ x[st.JOINT_VELOCITY_NED]
    z[3:6] = x[st.CANOPY_RATES_FRD]
    z[6:9] = euler_from_quat(x[st.CANOPY_QUAT])
    z[9:12] = x[st.PAYLOAD_RATES_FRD]
    z[12:15] = euler_from_quat(x[st.PAYLOAD_QUAT])
    return z


def from_minimal(z: np.ndarray, position_ned_m: np.ndarray) -> np.ndarray:
    qc = quat_from_euler(*z[6:9])
    qb = quat_from_euler(*z[12:15])
    return st.make_state(position_ned_m, quat_to_dcm(qc) @ z[0:3], qc, qb, z[3:6], z[9:12])


def minimal_rates(plant: Plant, z, controls, env, position_ned_m) -> np.ndarray:
    """dz/dt of the minimal coordinates."""
    x = from_minimal(z, position_ned_m)
    xdot, _ = plant.derivative(x, controls, env)
    rc = quat_to_dcm(x[st.CANOPY_QUAT])
    zdot = np.empty(15)
    zdot[0:3] = rc.T @ xdot[st.JOINT_VELOCITY_NED] - np.cross(z[3:6], z[0:3])
    zdot[3:6] = xdot[st.CANOPY_RATES_FRD]
    zdot[6:9] = euler_rates(z[6], z[7], z[3:6])
    zdot[9:12] = xdot[st.PAYLOAD_RATES_FRD]
    zdot[12:15] = euler_rates(z[12], z[13], z[9:12])
    return zdot


@dataclass(frozen=True)
class Linearisation:
    a: np.ndarray               # 15x15
    b: np.ndarray               # 15x2, columns: brake_sym, brake_asym
    z0: np.ndarray
    coupling: float             # largest |entry| linking the two channels (0 when symmetric)

    @property
    def longitudinal(self) -> np.ndarray:
        return self.a[np.ix_(LONGITUDINAL, LONGITUDINAL)]

    @property
    def lateral(self) -> np.ndarray:
        return self.a[np.ix_(LATERAL, LATERAL)]


def linearise(plant: Plant, trim: Trim, relative_step: float = 1e-6) -> Linearisation:
    x0 = trim.state
    pos = x0[st.JOINT_POSITION_NED]
    env = st.make_env(trim.density_kgpm3)
    z0 = to_minimal(x0)
    u0 = np.array([trim.brake_sym, trim.brake_sym])
    a = np.empty((15, 15))
    for i in range(15):
        h = relative_step * max(1.0, abs(z0[i]))
        zp, zm = z0.copy(), z0.copy()
        zp[i] += h
        zm[i] -= h
        a[:, i] = (minimal_rates(plant, zp, u0, env, pos)
                   - minimal_rates(plant, zm, u0, env, pos)) / (2 * h)
    b = np.empty((15, 2))
    h = 1e-6
    for j, du in enumerate(([h, h], [-h / 2, h / 2])):   # symmetric, asymmetric
        du = np.array(du)
        b[:, j] = (minimal_rates(plant, z0, u0 + du, env, pos)
                   - minimal_rates(plant, z0, u0 - du, env, pos)) / (2 * h)
    coupling = max(np.max(np.abs(a[np.ix_(LONGITUDINAL, LATERAL)])),
                   np.max(np.abs(a[np.ix_(LATERAL, LONGITUDINAL)])))
    return Linearisation(a, b, z0, float(coupling))
