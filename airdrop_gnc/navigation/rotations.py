"""Quaternion and rotation helpers for the navigation filters (pure numpy).

Convention: Hamilton quaternions, scalar first ``(w, x, y, z)``.  ``quat_frd_to_ned``
maps a vector from payload FRD axes into NED: ``v_ned = dcm_frd_to_ned(q) @ v_frd``.
Euler angles are the aerospace 3-2-1 sequence (yaw about down, pitch, roll);
heading = yaw [rad], clockwise from north seen from above.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = [
    'dcm_frd_to_ned',
    'euler_321_from_quat',
    'quat_from_euler_321',
    'quat_from_rotvec',
    'quat_multiply',
    'quat_normalize',
    'skew',
    'wrap_angle_rad',
    'yaw_from_quat_rad',
]


def skew(v: np.ndarray) -> np.ndarray:
    """Cross-product matrix: ``skew(a) @ b == np.cross(a, b)``."""
    return np.array([[0.0, -v[2], v[1]],
                     [v[2], 0.0, -v[0]],
                     [-v[1], v[0], 0.0]])


def quat_multiply(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product ``a * b`` (rotate by ``b`` first, then by ``a``)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


def quat_normalize(q: np.ndarray) -> np.ndarray:
    """Unit quaternion with a non-negative scalar part."""
    q = np.asarray(q, dtype=float)
    q = q / math.sqrt(float(q @ q))
    return -q if q[0] < 0.0 else q


def quat_from_rotvec(phi: np.ndarray) -> np.ndarray:
    """Quaternion of a rotation vector ``phi`` [rad] (axis * angle)."""
    phi = np.asarray(phi, dtype=float)
    angle = math.sqrt(float(phi @ phi))
    if angle < 1e-8:
        # Second-order series: exact to rounding for such small angles.
        q = np.array([1.0 - angle * angle / 8.0, 0.5 * phi[0], 0.5 * phi[1], 0.5 * phi[2]])
        return q / math.sqrt(float(q @ q))
    s = math.sin(0.5 * angle) / angle
    return np.array([math.cos(0.5 * angle), s * phi[0], s * phi[1], s * phi[2]])


def dcm_frd_to_ned(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion (FRD -> NED)."""
    w, x, y, z = q
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)]])


def quat_from_euler_321(roll_rad: float, pitch_rad: float, yaw_rad: float) -> np.ndarray:
    """Quaternion FRD -> NED of 3-2-1 Euler angles [rad]."""
    cr, sr = math.cos(0.5 * roll_rad), math.sin(0.5 * roll_rad)
    cp, sp = math.cos(0.5 * pitch_rad), math.sin(0.5 * pitch_rad)
    cy, sy = math.cos(0.5 * yaw_rad), math.sin(0.5 * yaw_rad)
    return quat_normalize(np.array([
        cr * cp * cy + sr * sp * sy,
        sr * cp * cy - cr * sp * sy,
        cr * sp * cy + sr * cp * sy,
        cr * cp * sy - sr * sp * cy]))


def euler_321_from_quat(q: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) [rad] of a unit quaternion FRD -> NED."""
    w, x, y, z = q
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    pitch = math.asin(max(-1.0, min(1.0, 2.0 * (w * y - x * z))))
    yaw = math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return roll, pitch, yaw


def yaw_from_quat_rad(q: np.ndarray) -> float:
    """Heading (3-2-1 yaw) [rad] in (-pi, pi], clockwise from north."""
    w, x, y, z = q
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def wrap_angle_rad(angle_rad):
    """Wrap an angle (or array of angles) [rad] into [-pi, pi)."""
    wrapped = (np.asarray(angle_rad, dtype=float) + math.pi) % (2.0 * math.pi) - math.pi
    return float(wrapped) if wrapped.ndim == 0 else wrapped
