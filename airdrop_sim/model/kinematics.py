"""Truth kinematics of the payload (where the avionics ride), from a state and its derivative."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.accelerate import best
from airdrop_sim.model.kernel import cross


@dataclass(frozen=True)
class PayloadTruth:
    """Payload mass centre in the drop-zone NED frame; body quantities in payload FRD."""

    t_s: float
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    acceleration_ned_mps2: np.ndarray      # inertial acceleration
    quat_frd_to_ned: np.ndarray            # scalar first
    rates_frd_radps: np.ndarray
    angular_acceleration_frd_radps2: np.ndarray
    specific_force_frd_mps2: np.ndarray    # what an ideal accelerometer reads: R^T (a - g)
    gravity_mps2: float


def payload_truth(packed: np.ndarray, t_s: float, x: np.ndarray, xdot: np.ndarray) -> PayloadTruth:
    rb = best().quat_to_dcm(x[st.PAYLOAD_QUAT])
    rho_b = packed[pk.PAYLOAD_CG_AT:pk.PAYLOAD_CG_AT + 3]
    wb = x[st.PAYLOAD_RATES_FRD]
    dwb = xdot[st.PAYLOAD_RATES_FRD]
    # the cross products on floats, not numpy scalars (same arithmetic, 5x faster)
    w, r, dw = wb.tolist(), rho_b.tolist(), dwb.tolist()
    pos = x[st.JOINT_POSITION_NED] + rb @ rho_b
    vel = x[st.JOINT_VELOCITY_NED] + rb @ np.array(cross(w, r))
    rel_acc = np.add(cross(dw, r), cross(w, cross(w, r)))
    acc = xdot[st.JOINT_VELOCITY_NED] + rb @ rel_acc
    g = packed[pk.GRAVITY_AT]
    f_body = rb.T @ (acc - np.array([0.0, 0.0, g]))
    return PayloadTruth(t_s, pos, vel, acc, x[st.PAYLOAD_QUAT].copy(), wb.copy(), dwb.copy(),
                        f_body, g)
