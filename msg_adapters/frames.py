"""Frame conversions between the physics/GNC side and the ROS side.

Physics/GNC side: world frame local NED (north, east, down) about the drop-zone origin,
body frames FRD (forward, right, down), quaternions scalar-first ``(w, x, y, z)`` that
rotate body FRD vectors into NED (``v_ned = R(q) @ v_frd``), compass heading 0 = north,
clockwise positive.

ROS side (REP-103/105): ``map`` is ENU (east, north, up), ``base_link``/``imu_link`` are FLU
(forward, left, up), yaw 0 = east, counter-clockwise positive.  Quaternions here stay
scalar-first; only `messages` touches the (x, y, z, w) fields of geometry_msgs.

Both axis changes are exact permutations with sign flips (and each is its own inverse)::

    T_ned2enu = [[0, 1, 0], [1, 0, 0], [0, 0, -1]]        T_frd2flu = diag(1, -1, -1)
    R_enu_flu = T_ned2enu @ R_ned_frd @ T_frd2flu      (T_frd2flu = T_flu2frd)

so vectors and covariances are converted by indexing (bit-exact, NaN stays in its component),
and attitudes by composing with the two fixed 180-degree rotations.

Covariances: 3x3 blocks transform as ``C' = T C T^T``; 6x6 blocks are ordered
(x, y, z, rotX, rotY, rotZ) as in REP-103 / geometry_msgs, and both the linear and the
rotational 3x3 blocks (and their cross blocks) are taken about the axes of the same frame.
Every function accepts one item or a stack (leading batch axes).
"""

from __future__ import annotations

import math

import numpy as np

from msg_adapters import _checks

__all__ = [
    'T_NED2ENU', 'T_FRD2FLU', 'Q_ENU_NED', 'Q_FRD_FLU',
    'ned_to_enu', 'enu_to_ned', 'frd_to_flu', 'flu_to_frd',
    'quat_multiply', 'quat_conjugate', 'quat_normalize', 'quat_to_matrix', 'matrix_to_quat',
    'quat_frd_ned_to_flu_enu', 'quat_flu_enu_to_frd_ned',
    'heading_ned_to_yaw_enu', 'yaw_enu_to_heading_ned', 'wrap_pi', 'wrap_2pi',
    'rotate_covariance', 'covariance_ned_to_enu', 'covariance_enu_to_ned',
    'covariance_frd_to_flu', 'covariance_flu_to_frd',
]

#: Axis change NED -> ENU (a proper rotation, its own inverse).
T_NED2ENU = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: Axis change FRD -> FLU (a 180-degree rotation about x, its own inverse).
T_FRD2FLU = np.diag([1.0, -1.0, -1.0])
#: Scalar-first quaternion of T_NED2ENU: 180 degrees about (1, 1, 0)/sqrt(2).
Q_ENU_NED = np.array([0.0, math.sqrt(0.5), math.sqrt(0.5), 0.0])
#: Scalar-first quaternion of T_FRD2FLU: 180 degrees about x.
Q_FRD_FLU = np.array([0.0, 1.0, 0.0, 0.0])

# Right factor of the body-axis change: the same rotation as Q_FRD_FLU, with the sign chosen
# so that a level, north-pointing body (identity) maps to (sqrt(.5), 0, 0, sqrt(.5)), w > 0.
_Q_RIGHT = -Q_FRD_FLU

# Each axis change as an index permutation and signs: out[i] = sign[i] * in[perm[i]].
_NED_ENU_PERM, _NED_ENU_SIGN = np.array([1, 0, 2]), np.array([1.0, 1.0, -1.0])
_FRD_FLU_PERM, _FRD_FLU_SIGN = np.array([0, 1, 2]), np.array([1.0, -1.0, -1.0])


def _vec(name: str, v) -> np.ndarray:
    return _checks.array(name, v, trailing=(3,), finite=False)


def ned_to_enu(v_ned) -> np.ndarray:
    """(north, east, down) -> (east, north, up); shape (3,) or (..., 3)."""
    v = _vec('v_ned', v_ned)
    return v[..., _NED_ENU_PERM] * _NED_ENU_SIGN + 0.0   # + 0.0: no negative zeros


def enu_to_ned(v_enu) -> np.ndarray:
    """(east, north, up) -> (north, east, down); shape (3,) or (..., 3)."""
    v = _vec('v_enu', v_enu)
    return v[..., _NED_ENU_PERM] * _NED_ENU_SIGN + 0.0   # + 0.0: no negative zeros


def frd_to_flu(v_frd) -> np.ndarray:
    """(forward, right, down) -> (forward, left, up); shape (3,) or (..., 3)."""
    v = _vec('v_frd', v_frd)
    return v[..., _FRD_FLU_PERM] * _FRD_FLU_SIGN + 0.0


def flu_to_frd(v_flu) -> np.ndarray:
    """(forward, left, up) -> (forward, right, down); shape (3,) or (..., 3)."""
    v = _vec('v_flu', v_flu)
    return v[..., _FRD_FLU_PERM] * _FRD_FLU_SIGN + 0.0


# --------------------------------------------------------------------------- quaternions

def quat_multiply(a, b) -> np.ndarray:
    """Hamilton product a (x) b of scalar-first quaternions; R(a (x) b) = R(a) @ R(b)."""
    a = _checks.array('a', a, trailing=(4,), finite=False)
    b = _checks.array('b', b, trailing=(4,), finite=False)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw], axis=-1)


def quat_conjugate(q) -> np.ndarray:
    """(w, -x, -y, -z): the inverse rotation of a unit quaternion."""
    q = _checks.array('q', q, trailing=(4,), finite=False)
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q, name: str = 'q') -> np.ndarray:
    """Unit quaternion; ValueError naming `name` if non-finite or of (near) zero norm."""
    q = _checks.array(name, q, trailing=(4,))
    norm = np.linalg.norm(q, axis=-1, keepdims=True)
    if np.any(norm < 1e-9):
        raise ValueError(f'{name} must have a non-zero norm')
    return q / norm


def quat_to_matrix(q_wxyz) -> np.ndarray:
    """Rotation matrix (..., 3, 3) of a scalar-first quaternion (normalised first)."""
    q = quat_normalize(q_wxyz, 'q_wxyz')
    w, x, y, z = np.moveaxis(q, -1, 0)
    m = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                  2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                  2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=-1)
    return m.reshape(q.shape[:-1] + (3, 3))


def matrix_to_quat(r) -> np.ndarray:
    """Scalar-first unit quaternion with w >= 0 of a rotation matrix (..., 3, 3).

    Shepperd's method: the largest of w, x, y, z is computed from the trace, the others from
    off-diagonal sums, so it is accurate for every rotation including 180 degrees.
    """
    r = _checks.array('r', r, trailing=(3, 3))
    m = r.reshape(-1, 3, 3)
    out = np.empty((m.shape[0], 4))
    for k, a in enumerate(m):
        tr = a[0, 0] + a[1, 1] + a[2, 2]
        cand = np.array([tr, a[0, 0], a[1, 1], a[2, 2]])
        i = int(np.argmax(cand))
        if i == 0:
            s = 2.0 * math.sqrt(max(1.0 + tr, 0.0))
            q = [s / 4, (a[2, 1] - a[1, 2]) / s, (a[0, 2] - a[2, 0]) / s, (a[1, 0] - a[0, 1]) / s]
        elif i == 1:
            s = 2.0 * math.sqrt(max(1.0 + a[0, 0] - a[1, 1] - a[2, 2], 0.0))
            q = [(a[2, 1] - a[1, 2]) / s, s / 4, (a[0, 1] + a[1, 0]) / s, (a[0, 2] + a[2, 0]) / s]
        elif i == 2:
            s = 2.0 * math.sqrt(max(1.0 - a[0, 0] + a[1, 1] - a[2, 2], 0.0))
            q = [(a[0, 2] - a[2, 0]) / s, (a[0, 1] + a[1, 0]) / s, s / 4, (a[1, 2] + a[2, 1]) / s]
        else:
            s = 2.0 * math.sqrt(max(1.0 - a[0, 0] - a[1, 1] + a[2, 2], 0.0))
            q = [(a[1, 0] - a[0, 1]) / s, (a[0, 2] + a[2, 0]) / s, (a[1, 2] + a[2, 1]) / s, s / 4]
        q = np.asarray(q)
        q /= np.linalg.norm(q)
        out[k] = -q if q[0] < 0 else q
    return out.reshape(r.shape[:-2] + (4,))


def quat_frd_ned_to_flu_enu(q_frd_ned_wxyz) -> np.ndarray:
    """Attitude of the FLU body in ENU from the attitude of the FRD body in NED.

    Input: q rotating FRD vectors into NED; output: q rotating FLU vectors into ENU, i.e. the
    orientation of ``base_link`` in ``map``.  Both scalar-first; the input is normalised.
    ``R(out) = T_ned2enu @ R(in) @ T_frd2flu``.  The map is linear in q (sign not
    canonicalised; identity -> (sqrt(.5), 0, 0, sqrt(.5))), so `quat_flu_enu_to_frd_ned`
    returns the input quaternion itself, not its negative.
    """
    q = quat_normalize(q_frd_ned_wxyz, 'q_frd_ned_wxyz')
    return quat_multiply(quat_multiply(Q_ENU_NED, q), _Q_RIGHT)


def quat_flu_enu_to_frd_ned(q_flu_enu_wxyz) -> np.ndarray:
    """Inverse of `quat_frd_ned_to_flu_enu`: FLU->ENU attitude to FRD->NED attitude."""
    q = quat_normalize(q_flu_enu_wxyz, 'q_flu_enu_wxyz')
    return quat_multiply(quat_multiply(quat_conjugate(Q_ENU_NED), q), quat_conjugate(_Q_RIGHT))


# --------------------------------------------------------------------------- angles

def wrap_pi(angle_rad):
    """Angle wrapped to [-pi, pi)."""
    return np.mod(np.asarray(angle_rad, dtype=float) + math.pi, 2 * math.pi) - math.pi


def wrap_2pi(angle_rad):
    """Angle wrapped to [0, 2 pi)."""
    out = np.mod(np.asarray(angle_rad, dtype=float), 2 * math.pi)
    return np.where(out >= 2 * math.pi, 0.0, out)


def _scalar_or_array(x):
    return float(x) if np.ndim(x) == 0 else x


def heading_ned_to_yaw_enu(heading_rad):
    """Compass heading (0 = north, clockwise) [rad] -> ENU yaw (0 = east, CCW) in [-pi, pi)."""
    return _scalar_or_array(wrap_pi(math.pi / 2 - np.asarray(heading_rad, dtype=float)))


def yaw_enu_to_heading_ned(yaw_rad):
    """ENU yaw (0 = east, CCW) [rad] -> compass heading (0 = north, clockwise) in [0, 2 pi)."""
    return _scalar_or_array(wrap_2pi(math.pi / 2 - np.asarray(yaw_rad, dtype=float)))


# --------------------------------------------------------------------------- covariances

def _cov_blocks(name: str, cov) -> tuple[np.ndarray, int, bool]:
    """(stack of square matrices, n, was_flat) for 3x3/6x6 covariances or their flat forms."""
    c = _checks.array(name, cov, finite=False)
    if c.ndim >= 1 and c.shape[-1] in (9, 36) and (c.ndim == 1 or c.shape[-2:] not in
                                                   ((3, 3), (6, 6))):
        n = 3 if c.shape[-1] == 9 else 6
        return c.reshape(c.shape[:-1] + (n, n)), n, True
    if c.ndim >= 2 and c.shape[-2:] in ((3, 3), (6, 6)):
        return c, c.shape[-1], False
    raise ValueError(f'{name} must be 3x3 or 6x6 (or flat 9 / 36), got shape {c.shape}')


def _permute_cov(name: str, cov, perm: np.ndarray, sign: np.ndarray) -> np.ndarray:
    c, n, flat = _cov_blocks(name, cov)
    if n == 6:
        perm = np.concatenate([perm, perm + 3])
        sign = np.concatenate([sign, sign])
    out = c[..., perm[:, None], perm[None, :]] * (sign[:, None] * sign[None, :]) + 0.0
    return out.reshape(out.shape[:-2] + (n * n,)) if flat else out


def rotate_covariance(cov, r) -> np.ndarray:
    """``R C R^T`` for a 3x3 block, ``blkdiag(R, R) C blkdiag(R, R)^T`` for a 6x6 block.

    `cov` may be flat (9 or 36, row-major, as in ROS messages); the result keeps its form.
    `r` maps vectors of the input frame into the output frame.
    """
    c, n, flat = _cov_blocks('cov', cov)
    r = _checks.array('r', r, shape=(3, 3))
    big = r if n == 3 else np.block([[r, np.zeros((3, 3))], [np.zeros((3, 3)), r]])
    out = big @ c @ big.T
    return out.reshape(out.shape[:-2] + (n * n,)) if flat else out


def covariance_ned_to_enu(cov_ned) -> np.ndarray:
    """3x3 or 6x6 (x, y, z, rotX, rotY, rotZ) covariance from NED axes to ENU axes (exact)."""
    return _permute_cov('cov_ned', cov_ned, _NED_ENU_PERM, _NED_ENU_SIGN)


def covariance_enu_to_ned(cov_enu) -> np.ndarray:
    """3x3 or 6x6 covariance from ENU axes to NED axes (exact)."""
    return _permute_cov('cov_enu', cov_enu, _NED_ENU_PERM, _NED_ENU_SIGN)


def covariance_frd_to_flu(cov_frd) -> np.ndarray:
    """3x3 or 6x6 covariance from FRD axes to FLU axes (exact)."""
    return _permute_cov('cov_frd', cov_frd, _FRD_FLU_PERM, _FRD_FLU_SIGN)


def covariance_flu_to_frd(cov_flu) -> np.ndarray:
    """3x3 or 6x6 covariance from FLU axes to FRD axes (exact)."""
    return _permute_cov('cov_flu', cov_flu, _FRD_FLU_PERM, _FRD_FLU_SIGN)
