"""The one place that names the 9-DoF state vector.

The state holds the confluence point (the joint between canopy and payload) and the
attitude and body rates of both bodies.  Positions are NED relative to the drop-zone
origin, body frames are FRD, quaternions are scalar-first and rotate body vectors into
NED.  Nothing outside this module indexes the state by bare numbers.

The integer offsets (``*_AT``) exist for the compiled kernel, which cannot use slices
held in globals; everything else uses the slices.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

JOINT_POSITION_NED_AT = 0    # [m]
JOINT_VELOCITY_NED_AT = 3    # [m/s], inertial
CANOPY_QUAT_AT = 6           # canopy FRD -> NED
PAYLOAD_QUAT_AT = 10         # payload FRD -> NED
CANOPY_RATES_FRD_AT = 14     # [rad/s], canopy angular velocity in the canopy frame
PAYLOAD_RATES_FRD_AT = 17    # [rad/s], payload angular velocity in the payload frame
STATE_SIZE = 20

JOINT_POSITION_NED = slice(JOINT_POSITION_NED_AT, JOINT_POSITION_NED_AT + 3)
JOINT_VELOCITY_NED = slice(JOINT_VELOCITY_NED_AT, JOINT_VELOCITY_NED_AT + 3)
CANOPY_QUAT = slice(CANOPY_QUAT_AT, CANOPY_QUAT_AT + 4)
PAYLOAD_QUAT = slice(PAYLOAD_QUAT_AT, PAYLOAD_QUAT_AT + 4)
CANOPY_RATES_FRD = slice(CANOPY_RATES_FRD_AT, CANOPY_RATES_FRD_AT + 3)
PAYLOAD_RATES_FRD = slice(PAYLOAD_RATES_FRD_AT, PAYLOAD_RATES_FRD_AT + 3)

STATE_NAMES = (
    'joint_north_m', 'joint_east_m', 'joint_down_m',
    'joint_vn_mps', 'joint_ve_mps', 'joint_vd_mps',
    'canopy_qw', 'canopy_qx', 'canopy_qy', 'canopy_qz',
    'payload_qw', 'payload_qx', 'payload_qy', 'payload_qz',
    'canopy_p_radps', 'canopy_q_radps', 'canopy_r_radps',
    'payload_p_radps', 'payload_q_radps', 'payload_r_radps',
)

# Inputs to the right-hand side besides the state.
CONTROL_SIZE = 2             # left and right trailing-edge deflection, fraction of full stroke
BRAKE_LEFT_AT = 0
BRAKE_RIGHT_AT = 1

ENV_SIZE = 7                 # air density, wind at the canopy, wind at the payload
ENV_DENSITY_AT = 0           # [kg/m^3]
ENV_WIND_CANOPY_NED_AT = 1   # [m/s]
ENV_WIND_PAYLOAD_NED_AT = 4  # [m/s]


@dataclass(frozen=True)
class StateView:
    """Named, copied views of one state vector (for code that reads rather than integrates)."""

    joint_position_ned_m: np.ndarray
    joint_velocity_ned_mps: np.ndarray
    canopy_quat: np.ndarray
    payload_quat: np.ndarray
    canopy_rates_frd_radps: np.ndarray
    payload_rates_frd_radps: np.ndarray

    @classmethod
    def of(cls, x: np.ndarray) -> 'StateView':
        x = np.asarray(x, dtype=float)
        if x.shape != (STATE_SIZE,):
            raise ValueError(f'state must have shape ({STATE_SIZE},), got {x.shape}')
        return cls(x[JOINT_POSITION_NED].copy(), x[JOINT_VELOCITY_NED].copy(),
                   x[CANOPY_QUAT].copy(), x[PAYLOAD_QUAT].copy(),
                   x[CANOPY_RATES_FRD].copy(), x[PAYLOAD_RATES_FRD].copy())


def make_state(joint_position_ned_m, joint_velocity_ned_mps, canopy_quat, payload_quat,
               canopy_rates_frd_radps=(0.0, 0.0, 0.0),
               payload_rates_frd_radps=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Assemble a state vector from its named parts (quaternions are normalised)."""
    x = np.zeros(STATE_SIZE)
    x[JOINT_POSITION_NED] = joint_position_ned_m
    x[JOINT_VELOCITY_NED] = joint_velocity_ned_mps
    qc = np.asarray(canopy_quat, dtype=float)
    qb = np.asarray(payload_quat, dtype=float)
    x[CANOPY_QUAT] = qc / np.linalg.norm(qc)
    x[PAYLOAD_QUAT] = qb / np.linalg.norm(qb)
    x[CANOPY_RATES_FRD] = canopy_rates_frd_radps
    x[PAYLOAD_RATES_FRD] = payload_rates_frd_radps
    if not np.all(np.isfinite(x)):
        raise ValueError('state has non-finite entries')
    return x


def make_env(density_kgpm3: float, wind_canopy_ned_mps=(0.0, 0.0, 0.0),
             wind_payload_ned_mps=(0.0, 0.0, 0.0)) -> np.ndarray:
    """Assemble the environment vector the right-hand side reads."""
    env = np.zeros(ENV_SIZE)
    env[ENV_DENSITY_AT] = density_kgpm3
    env[ENV_WIND_CANOPY_NED_AT:ENV_WIND_CANOPY_NED_AT + 3] = wind_canopy_ned_mps
    env[ENV_WIND_PAYLOAD_NED_AT:ENV_WIND_PAYLOAD_NED_AT + 3] = wind_payload_ned_mps
    return env


def make_controls(brake_left: float, brake_right: float) -> np.ndarray:
    """Left/right trailing-edge deflection as fractions of the full stroke [0, 1]."""
    u = np.zeros(CONTROL_SIZE)
    u[BRAKE_LEFT_AT] = brake_left
    u[BRAKE_RIGHT_AT] = brake_right
    return u
