"""Euler angles (ZYX: yaw, pitch, roll) and scalar-first quaternions, body FRD -> NED."""

from __future__ import annotations

import math

import numpy as np


def quat_from_euler(roll_rad: float, pitch_rad: float, yaw_rad: float) -> np.ndarray:
    cr, sr = math.cos(roll_rad / 2), math.sin(roll_rad / 2)
    cp, sp = math.cos(pitch_rad / 2), math.sin(pitch_rad / 2)
    cy, sy = math.cos(yaw_rad / 2), math.sin(yaw_rad / 2)
    return np.array([cr * cp * cy + sr * sp * sy,
                     sr * cp * cy - cr * sp * sy,
                     cr * sp * cy + sr * cp * sy,
                     cr * cp * sy - sr * sp * cy])


def euler_from_quat(q) -> tuple[float, float, float]:
    """(roll, pitch, yaw) [rad] of a scalar-first quaternion."""
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    roll = math.atan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2 * (w * y - z * x))))
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    return roll, pitch, yaw


def euler_rates(roll_rad: float, pitch_rad: float, rates_frd) -> np.ndarray:
    """d(roll, pitch, yaw)/dt from body rates (p, q, r) [rad/s]."""
    p, q, r = rates_frd
    sr, cr = math.sin(roll_rad), math.cos(roll_rad)
    tp, cp = math.tan(pitch_rad), math.cos(pitch_rad)
    return np.array([p + (q * sr + r * cr) * tp, q * cr - r * sr, (q * sr + r * cr) / cp])
