"""Error-state (multiplicative) EKF for the payload: IMU strapdown + GNSS, baro, magnetometer.

Contract (explicit state, no clocks):

    state = nav_init(params, gnss=first_fix, mag=mag_sample)     # or initial=NavInitialCondition
    state, estimate = nav_step(state, NavSamples(imu, gnss, baro, mag), params)

Design
------
* Nominal state: position NED, velocity NED, quaternion FRD -> NED, gyro bias,
  accelerometer bias, baro bias (see ``layout``).  Error covariance 16 x 16: the 15
  classic INS error states plus the baro bias.  Attitude error is a global (NED)
  rotation vector, so its z component is the heading error.
* Predict with every IMU sample: dt from consecutive IMU time stamps, trapezoidal
  (average of consecutive samples) attitude / velocity update, first-order transition
  matrix with the dt^2 position terms; gaps longer than ``imu_max_step_s`` are split.
* Updates (Joseph form, symmetrised, multiplicative attitude reset):
  - GNSS position (3) and GNSS velocity (3), two independently gated updates, noise
    from the fix's own sigmas (with floors); a receiver's height error correlated over
    ``gnss_vertical_error_time_s`` raises the vertical variance by 1 + 2 tau f (the fixes
    of one correlation time are not independent, and counted as such they would pull
    the height onto the receiver's error);
  - baro height = ISA pressure altitude - ground altitude, modelled -down + baro_bias;
    the bias is set from the first sample (absorbing the ISA offset and the GNSS height
    error of that moment), or with ``baro_reference='drop_zone'`` (a barometer set
    against the drop zone's reference) starts at 0 with ``init_baro_bias_sigma_m``; then
    it is tracked as a random walk, observable against GNSS height;
  - magnetometer heading: the measured field is rotated to NED with the estimated
    attitude and the angle of its horizontal part is compared with the reference
    field's.  H is the exact linearisation (-1 on the heading error plus the tilt
    coupling of the vertical field, m_d / m_h = 2.25 by default), but the gain on roll
    and pitch is zeroed (Schmidt "consider" update, ``mag_corrects_tilt=False``): a
    magnetic disturbance cannot tilt the attitude, yet the heading covariance knows how
    much tilt error the measured heading carries.
  No gravity-vector (accelerometer tilt) update: under a swinging payload the
  accelerometer does not point along gravity.  Tilt comes from GNSS velocity.
* Gating: Mahalanobis distance against the chi-square quantile ``gate_probability``
  per update; rejections are counted.  After ``gnss_reset_after_rejections``
  consecutive rejected GNSS positions (or velocities) the filter resets that block to
  the measurement instead of diverging silently.
* Latency: every IMU step leaves a checkpoint (nominal state, covariance, counters)
  for ``history_s``.  A measurement whose epoch is older than the newest IMU sample is
  inserted at its epoch and the filter is re-propagated from there (rewind and replay),
  so a fix delivered late gives the same result as one delivered on time.  Fixes older
  than the history (or every late fix with ``gnss_latency_handling='extrapolate'``) are
  moved to the current time with the filter's acceleration (p + v d + a d^2 / 2,
  v + a d) and fused with the acceleration error (tilt, accelerometer bias) in H, since
  it is the filter's own error; fixes older than ``gnss_max_age_s`` are dropped.  Baro
  and magnetometer samples older than the history are dropped (counted stale).
  In sequence, a measurement is applied at the last IMU time at or before its stamp
  (GNSS and baro moved to that time by the velocity, at most one IMU interval).
* Invalid input (NaN / inf, GNSS without fix or with non-finite sigmas, baro outside
  the ISA range, a magnetometer norm far from the reference) is rejected and counted,
  never fused.  IMU samples at or before the start, duplicates and out-of-order ones
  are counted and skipped.
"""

from __future__ import annotations

import bisect
import dataclasses
import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Sequence

import numpy as np
from scipy.stats import chi2

from airdrop_sim.environment import pressure_altitude_m
from airdrop_sim.params_io import ParameterError, spec, validate

from .estimate import NavEstimate
from .layout import (
    E_ACCEL_BIAS, E_ATT, E_BARO_BIAS, E_GYRO_BIAS, E_NAV, E_POS, E_VEL, ERROR_SIZE,
    NOMINAL_SIZE, X_ACCEL_BIAS, X_BARO_BIAS, X_GYRO_BIAS, X_POS, X_QUAT, X_VEL)
from .rotations import quat_from_euler_321, quat_normalize, wrap_angle_rad, yaw_from_quat_rad
from .samples import GnssSampleLike, MagSampleLike, NavSamples

__all__ = [
    'NavCounters',
    'NavInitialCondition',
    'NavParams',
    'NavState',
    'nav_estimate',
    'nav_init',
    'nav_step',
]


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class NavParams:
    """Navigation filter parameters.  Noise densities are 1-sigma, continuous time."""

    # Environment.
    ground_altitude_msl_m: float = _f(0.0, ge=-500.0, le=9000.0,
                                      doc='drop-zone origin altitude above MSL')
    earth_field_ned_t: tuple[float, float, float] = _f(
        (2.0e-5, 0.0, 4.5e-5), ge=-1e-4, le=1e-4, doc='reference magnetic field, NED')
    gravity_mps2: float = _f(9.80665, gt=9.0, lt=10.5)

    # IMU error model.
    gyro_noise_radps_rthz: float = _f(0.005, gt=0.0, doc='angle random walk')
    accel_noise_mps2_rthz: float = _f(0.05, gt=0.0, doc='velocity random walk')
    gyro_bias_walk_radps_rts: float = _f(1e-4, ge=0.0, doc='gyro bias random walk [rad/s/sqrt(s)]')
    accel_bias_walk_mps2_rts: float = _f(1e-3, ge=0.0, doc='accel bias random walk')
    imu_max_step_s: float = _f(0.02, gt=0.0, le=0.1,
                               doc='longer IMU intervals are split into sub-steps')

    # Measurements.
    gnss_position_sigma_floor_m: float = _f(0.3, gt=0.0)
    gnss_velocity_sigma_floor_mps: float = _f(0.03, gt=0.0)
    gnss_latency_handling: str = _f('replay', choices=('replay', 'extrapolate'))
    gnss_max_age_s: float = _f(2.0, gt=0.0, doc='older fixes are dropped (stale)')
    gnss_extrapolation_accel_sigma_mps2: float = _f(
        0.3, ge=0.0, doc='unmodelled change of acceleration over the delay of an '
                         'extrapolated fix')
    gnss_vertical_error_time_s: float = _f(
        0.0, ge=0.0, doc='time constant of the receiver\'s height error (0: white); each '
                         'fix\'s vertical variance is raised by 1 + 2 tau f, so a run of '
                         'correlated fixes weighs about one independent fix per 2 tau')
    gnss_rate_hz: float = _f(5.0, gt=0.0, le=100.0, doc='fix rate f the above assumes')
    baro_reference: str = _f('first_sample', choices=('first_sample', 'drop_zone'),
                             doc='first_sample: the bias absorbs the first sample\'s offset '
                                 'from the GNSS height; drop_zone: the barometer was set '
                                 'against the drop zone\'s reference, its bias starts at 0 '
                                 'with init_baro_bias_sigma_m')
    baro_sigma_m: float = _f(0.5, gt=0.0, doc='baro height white noise')
    baro_bias_walk_m_rts: float = _f(0.05, ge=0.0, doc='baro bias random walk [m/sqrt(s)]')
    mag_sigma_t: float = _f(1.0e-6, gt=0.0, doc='magnetometer noise per axis [T]')
    mag_heading_sigma_floor_rad: float = _f(0.01, ge=0.0,
                                            doc='heading noise floor (disturbances)')
    mag_corrects_tilt: bool = _f(False, doc='False: heading-only (Schmidt) magnetometer update')
    mag_norm_tolerance: float = _f(0.3, gt=0.0, le=1.0,
                                   doc='reject |B| outside (1 +- tol) of the reference')

    # Gating and history.
    gate_probability: float = _f(0.9999, gt=0.5, lt=1.0)
    gnss_reset_after_rejections: int = _f(25, ge=1)
    history_s: float = _f(1.0, ge=0.0, le=10.0, doc='checkpoint history for late fixes')

    # Initialisation (first GNSS fix + magnetometer + level attitude).
    init_tilt_sigma_rad: float = _f(0.26, gt=0.0, le=1.0)
    init_heading_sigma_rad: float = _f(0.35, gt=0.0, le=3.2)
    init_gyro_bias_sigma_radps: float = _f(0.02, gt=0.0)
    init_accel_bias_sigma_mps2: float = _f(0.2, gt=0.0)
    init_baro_bias_sigma_m: float = _f(3.0, gt=0.0, doc='after the first-sample bias reset')

    # Output.
    valid_position_sigma_max_m: float = _f(30.0, gt=0.0,
                                           doc='horizontal 1-sigma beyond which valid=False')

    def __post_init__(self) -> None:
        validate(self)
        north, east, _ = self.earth_field_ned_t
        if math.hypot(north, east) < 1e-7:
            raise ParameterError('earth_field_ned_t', 'horizontal field too weak for '
                                 f'heading (< 1e-7 T), got {self.earth_field_ned_t}')


@dataclass(frozen=True)
class NavCounters:
    """How many samples of each kind were used or refused."""

    imu_used: int = 0
    imu_invalid: int = 0            # NaN / inf, or not after the previous sample
    imu_stale: int = 0              # at or before the filter's start
    gnss_position_fused: int = 0
    gnss_position_gated: int = 0
    gnss_velocity_fused: int = 0
    gnss_velocity_gated: int = 0
    gnss_resets: int = 0            # block reset after persistent rejections
    gnss_invalid: int = 0           # NaN / inf or no fix
    gnss_extrapolated: int = 0      # late fix fused by extrapolation (not replay)
    gnss_stale: int = 0             # older than gnss_max_age_s
    baro_fused: int = 0
    baro_gated: int = 0
    baro_invalid: int = 0
    baro_stale: int = 0
    mag_fused: int = 0
    mag_gated: int = 0
    mag_invalid: int = 0            # NaN / inf or |B| out of tolerance
    mag_stale: int = 0


_COUNTER_NAMES = tuple(f.name for f in dataclasses.fields(NavCounters))
_CI = {name: i for i, name in enumerate(_COUNTER_NAMES)}
_ZERO_COUNTS = (0,) * len(_COUNTER_NAMES)


@dataclass(frozen=True, eq=False)
class NavInitialCondition:
    """Known (truth-ish) initial state, instead of the first fix + magnetometer."""

    t_s: float
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    quat_frd_to_ned: np.ndarray
    gyro_bias_frd_radps: np.ndarray = field(default_factory=lambda: np.zeros(3))
    accel_bias_frd_mps2: np.ndarray = field(default_factory=lambda: np.zeros(3))
    baro_bias_m: float | None = None    # None: set from the first baro sample
    position_sigma_m: float = 1.0
    velocity_sigma_mps: float = 0.1
    attitude_sigma_rad: float = 0.02
    gyro_bias_sigma_radps: float | None = None   # None: params.init_*
    accel_bias_sigma_mps2: float | None = None


# --------------------------------------------------------------------------- internal

@dataclass(frozen=True, eq=False)
class _Imu:
    t_s: float
    gyro_frd_radps: np.ndarray
    accel_frd_mps2: np.ndarray


_GNSS, _BARO, _MAG = 0, 1, 2


@dataclass(frozen=True, eq=False)
class _Meas:
    """A checked, converted measurement.  ``data`` depends on ``kind``."""

    t_s: float
    kind: int
    data: tuple


@dataclass(frozen=True, eq=False)
class _Filter:
    """Everything that evolves: nominal state, covariance, fusion counters."""

    x: np.ndarray
    P: np.ndarray
    counts: tuple[int, ...]
    baro_bias_set: bool
    gnss_position_streak: int = 0
    gnss_velocity_streak: int = 0
    accel_ned_mps2: np.ndarray = field(default_factory=lambda: np.zeros(3))  # last IMU step


@dataclass(frozen=True, eq=False)
class _Node:
    """One IMU time: the filter right after predicting to ``t_s`` (``pre``), and the
    measurements applied at this time (epochs in [t_s, next node's t_s))."""

    t_s: float
    imu: _Imu | None
    pre: _Filter
    meas: tuple[_Meas, ...] = ()


@dataclass(frozen=True, eq=False)
class NavState:
    """The filter's complete state; treat as opaque, read it through the properties.

    ``current`` is the filter at ``t_s`` (the newest IMU time) after all measurements;
    ``history`` holds the checkpoints used to fuse late measurements.
    """

    t_s: float
    current: _Filter
    history: tuple[_Node, ...]
    ingest_counts: tuple[int, ...] = _ZERO_COUNTS

    @property
    def position_ned_m(self) -> np.ndarray:
        return self.current.x[X_POS].copy()

    @property
    def velocity_ned_mps(self) -> np.ndarray:
        return self.current.x[X_VEL].copy()

    @property
    def quat_frd_to_ned(self) -> np.ndarray:
        return self.current.x[X_QUAT].copy()

    @property
    def gyro_bias_frd_radps(self) -> np.ndarray:
        return self.current.x[X_GYRO_BIAS].copy()

    @property
    def accel_bias_frd_mps2(self) -> np.ndarray:
        return self.current.x[X_ACCEL_BIAS].copy()

    @property
    def baro_bias_m(self) -> float:
        return float(self.current.x[X_BARO_BIAS])

    @property
    def error_covariance(self) -> np.ndarray:
        """Full 16 x 16 error covariance (layout ``E_*``)."""
        return self.current.P.copy()

    @property
    def counters(self) -> NavCounters:
        return NavCounters(*(a + b for a, b in zip(self.current.counts, self.ingest_counts)))


@lru_cache(maxsize=32)
def _gate_threshold(probability: float, dof: int) -> float:
    return float(chi2.ppf(probability, dof))


def _finite_vector(value, size: int) -> np.ndarray | None:
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        return None
    if arr.ndim != 1:
        arr = arr.reshape(-1)
    if arr.shape != (size,) or not np.isfinite(arr).all():
        return None
    return arr


def _finite_scalar(value) -> float | None:
    try:
        v = float(value)
    except (TypeError, ValueError):
        return None
    return v if math.isfinite(v) else None


# ------------------------------------------------------------------------ the filter

def _qmul(a, b):
    """Hamilton product of two quaternions given as float tuples."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def _qexp(x, y, z):
    """Quaternion (float tuple) of the rotation vector (x, y, z) [rad]."""
    angle = math.sqrt(x * x + y * y + z * z)
    if angle < 1e-8:
        c, s = 1.0 - angle * angle / 8.0, 0.5
    else:
        c, s = math.cos(0.5 * angle), math.sin(0.5 * angle) / angle
    return (c, s * x, s * y, s * z)


def _qunit(q):
    w, x, y, z = q
    n = math.sqrt(w * w + x * x + y * y + z * z)
    if w < 0.0:
        n = -n
    return (w / n, x / n, y / n, z / n)


def _dcm(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([
        [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
        [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
        [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)]])


def _skew(x, y, z) -> np.ndarray:
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


_EYE3 = np.eye(3)
_EYE16 = np.eye(ERROR_SIZE)
_TILT = slice(E_ATT.start, E_ATT.start + 2)


_Q_CACHE_SIZE = 64      # distinct IMU intervals kept (the jitter of their last bits)


def _process_noise_matrix(q_diag: np.ndarray, dt: float) -> np.ndarray:
    """Discrete process noise over ``dt`` [s] (read-only)."""
    Q = np.diag(q_diag * dt)
    qa = q_diag[E_VEL.start]
    # Velocity random walk integrated into position (white acceleration noise).
    Q[E_POS, E_POS] += _EYE3 * (qa * dt ** 3 / 3.0)
    Q[E_POS, E_VEL] += _EYE3 * (qa * dt ** 2 / 2.0)
    Q[E_VEL, E_POS] += _EYE3 * (qa * dt ** 2 / 2.0)
    Q.setflags(write=False)
    return Q


@dataclass(frozen=True, eq=False)
class _Consts:
    """Per-parameter constants of the filter (computed once per NavParams)."""

    g_ned: np.ndarray
    q_diag: np.ndarray
    gate1: float
    gate3: float
    m_ref: np.ndarray
    mag_ref_angle_rad: float
    mag_var: float
    h_baro: np.ndarray
    h_mag: np.ndarray
    earth_field_norm_t: float
    q_by_dt: dict = field(default_factory=dict)     # dt [s] -> _process_noise_matrix


@lru_cache(maxsize=16)
def _consts(params: NavParams) -> _Consts:
    q = np.zeros(ERROR_SIZE)
    q[E_VEL] = params.accel_noise_mps2_rthz ** 2
    q[E_ATT] = params.gyro_noise_radps_rthz ** 2
    q[E_GYRO_BIAS] = params.gyro_bias_walk_radps_rts ** 2
    q[E_ACCEL_BIAS] = params.accel_bias_walk_mps2_rts ** 2
    q[E_BARO_BIAS] = params.baro_bias_walk_m_rts ** 2
    m = np.array(params.earth_field_ned_t, dtype=float)
    mh2 = m[0] ** 2 + m[1] ** 2
    h_baro = np.zeros(ERROR_SIZE)
    h_baro[E_POS.start + 2] = -1.0
    h_baro[E_BARO_BIAS] = 1.0
    # Horizontal angle of the field rotated to NED with the estimated attitude:
    # z = m + m x dtheta, so d(angle)/d(dtheta) = (m_n [m]x[1] - m_e [m]x[0]) / |m_h|^2
    # = (m_n m_d, m_e m_d, -|m_h|^2) / |m_h|^2: -1 on the heading error (a heading
    # error +d rotates the measured field by -d) and the tilt coupling of the vertical field.
    h_mag = np.zeros(ERROR_SIZE)
    h_mag[E_ATT] = np.array([m[0] * m[2], m[1] * m[2], -mh2]) / mh2
    return _Consts(
        g_ned=np.array([0.0, 0.0, params.gravity_mps2]),
        q_diag=q,
        gate1=_gate_threshold(params.gate_probability, 1),
        gate3=_gate_threshold(params.gate_probability, 3),
        m_ref=m,
        mag_ref_angle_rad=math.atan2(m[1], m[0]),
        mag_var=params.mag_sigma_t ** 2 / mh2 + params.mag_heading_sigma_floor_rad ** 2,
        h_baro=h_baro,
        h_mag=h_mag,
        earth_field_norm_t=float(np.linalg.norm(m)),
    )


class _Work:
    """Mutable scratch filter used inside one ``nav_step``; never escapes it.

    Arrays handed out by ``snapshot`` are never written to afterwards (every update
    rebinds ``x`` / ``P`` to new arrays); ``F`` and the noise cache are private scratch.
    """

    __slots__ = ('x', 'P', 'counts', 'baro_bias_set', 'pos_streak', 'vel_streak',
                 'accel_ned', 'params', 'c', 'F', 'q_dt', 'q_mat')

    def __init__(self, snap: _Filter, params: NavParams):
        self.x = snap.x
        self.P = snap.P
        self.counts = list(snap.counts)
        self.baro_bias_set = snap.baro_bias_set
        self.pos_streak = snap.gnss_position_streak
        self.vel_streak = snap.gnss_velocity_streak
        self.accel_ned = snap.accel_ned_mps2
        self.params = params
        self.c = _consts(params)
        self.F = np.eye(ERROR_SIZE)
        self.q_dt = math.nan
        self.q_mat = None

    def snapshot(self) -> _Filter:
        return _Filter(self.x, self.P, tuple(self.counts), self.baro_bias_set,
                       self.pos_streak, self.vel_streak, self.accel_ned)

    # ---- prediction

    def predict(self, prev: _Imu | None, cur: _Imu, dt_s: float) -> None:
        self.counts[_CI['imu_used']] += 1
        if prev is None:
            prev = cur
        n = max(1, math.ceil(dt_s / self.params.imu_max_step_s - 1e-9))
        if n == 1:
            self._strapdown(0.5 * (prev.gyro_frd_radps + cur.gyro_frd_radps),
                            0.5 * (prev.accel_frd_mps2 + cur.accel_frd_mps2), dt_s)
            return
        h = dt_s / n
        for i in range(n):
            a = (i + 0.5) / n          # midpoint of the sub-step, linear interpolation
            self._strapdown((1 - a) * prev.gyro_frd_radps + a * cur.gyro_frd_radps,
                            (1 - a) * prev.accel_frd_mps2 + a * cur.accel_frd_mps2, h)

    def _process_noise(self, dt: float) -> np.ndarray:
        if not abs(dt - self.q_dt) <= 1e-9 * dt:      # time stamps jitter in the last bits
            Q = self.c.q_by_dt.get(dt)                 # built once per exact step length
            if Q is None:
                Q = _process_noise_matrix(self.c.q_diag, dt)
                if len(self.c.q_by_dt) >= _Q_CACHE_SIZE:
                    self.c.q_by_dt.clear()
                self.c.q_by_dt[dt] = Q
            self.q_dt, self.q_mat = dt, Q
        return self.q_mat

    def _strapdown(self, gyro: np.ndarray, accel: np.ndarray, dt: float) -> None:
        x = self.x
        wx, wy, wz = (gyro - x[X_GYRO_BIAS]).tolist()
        f = accel - x[X_ACCEL_BIAS]
        q = tuple(x[X_QUAT].tolist())
        r_mid = _dcm(_qmul(q, _qexp(0.5 * dt * wx, 0.5 * dt * wy, 0.5 * dt * wz)))
        f_ned = r_mid @ f
        v0 = x[X_VEL]
        self.accel_ned = f_ned + self.c.g_ned
        v1 = v0 + self.accel_ned * dt
        xn = x.copy()
        xn[X_POS] = x[X_POS] + 0.5 * (v0 + v1) * dt
        xn[X_VEL] = v1
        xn[X_QUAT] = _qunit(_qmul(q, _qexp(dt * wx, dt * wy, dt * wz)))
        self.x = xn

        F = self.F
        sf = _skew(*f_ned.tolist())
        F[E_POS, E_VEL] = dt * _EYE3
        F[E_POS, E_ATT] = (-0.5 * dt * dt) * sf
        F[E_POS, E_ACCEL_BIAS] = (-0.5 * dt * dt) * r_mid
        F[E_VEL, E_ATT] = -dt * sf
        F[E_VEL, E_ACCEL_BIAS] = -dt * r_mid
        F[E_ATT, E_GYRO_BIAS] = -dt * r_mid
        P = F @ self.P @ F.T
        P += self._process_noise(dt)
        self.P = 0.5 * (P + P.T)

    # ---- update machinery

    def _update_block(self, sl: slice, y: np.ndarray, R: np.ndarray, gate: float,
                      H: np.ndarray | None = None) -> bool:
        """Gated Joseph-form update of a direct measurement of the states ``sl``
        (or of a general ``H`` if given)."""
        P = self.P
        if H is None:
            PHt = P[:, sl]
            S = P[sl, sl] + R
        else:
            PHt = P @ H.T
            S = H @ PHt + R
        try:
            S_inv = np.linalg.inv(S)
        except np.linalg.LinAlgError:
            return False
        d2 = float(y @ S_inv @ y)
        if not d2 <= gate:               # also rejects NaN
            return False
        K = PHt @ S_inv
        if H is None:
            IKH = _EYE16.copy()
            IKH[:, sl] -= K
        else:
            IKH = _EYE16 - K @ H
        self._finish(K @ y, IKH @ P @ IKH.T + K @ R @ K.T)
        return True

    def _update_scalar(self, h: np.ndarray, y: float, r: float, gate: float,
                       frozen: slice | None = None) -> bool:
        """Gated Joseph-form update of one scalar measurement with row ``h``.

        ``frozen``: states whose gain is zeroed (Schmidt "consider" update: their
        correlation with the measurement is kept in the covariance, their estimate is
        not moved).  Joseph form keeps the covariance right for that suboptimal gain.
        """
        P = self.P
        PHt = P @ h
        s = float(h @ PHt) + r
        if not (s > 0.0 and y * y / s <= gate):
            return False
        K = PHt / s
        if frozen is not None:
            K[frozen] = 0.0
        IKH = _EYE16 - np.outer(K, h)
        self._finish(K * y, IKH @ P @ IKH.T + np.outer(K, K) * r)
        return True

    def _finish(self, dx: np.ndarray, P: np.ndarray) -> None:
        """Inject the error estimate into the nominal state and reset the covariance."""
        x = self.x + np.concatenate([dx[0:6], np.zeros(4), dx[9:16]])
        tx, ty, tz = dx[E_ATT].tolist()
        x[X_QUAT] = _qunit(_qmul(_qexp(tx, ty, tz), tuple(self.x[X_QUAT].tolist())))
        self.x = x
        # Reset of the global attitude error: G = I + [dtheta/2]x on the attitude block.
        G = _EYE3 + 0.5 * _skew(tx, ty, tz)
        P[E_ATT, :] = G @ P[E_ATT, :]
        P[:, E_ATT] = P[:, E_ATT] @ G.T
        self.P = 0.5 * (P + P.T)

    def _reset_block(self, sl: slice, value: np.ndarray, R: np.ndarray) -> None:
        x = self.x.copy()
        x[sl] = value
        self.x = x
        P = self.P.copy()
        P[sl, :] = 0.0
        P[:, sl] = 0.0
        P[sl, sl] = R
        self.P = P
        self.counts[_CI['gnss_resets']] += 1

    # ---- measurements

    def apply(self, m: _Meas, t_node_s: float) -> None:
        if m.kind == _GNSS:
            self._gnss(m, t_node_s)
        elif m.kind == _BARO:
            self._baro(m, t_node_s)
        else:
            self._mag(m)

    def _gnss(self, m: _Meas, t_node_s: float) -> None:
        pos, vel, r_pos, r_vel, epoch_s = m.data
        # Move the fix from its epoch to the node time with the filter's acceleration:
        # at most one IMU interval back in sequence, the whole delay if extrapolated.
        d = t_node_s - epoch_s
        a = self.accel_ned
        pos = pos + vel * d + (0.5 * d * d) * a
        vel = vel + a * d
        h_pos = h_vel = None
        if abs(d) > 0.05:
            # Extrapolated fix: the filter's acceleration error da = -[f_ned]x dtheta
            # - R dba enters the moved fix (z_v = v - da d, z_p = p - da d^2 / 2), so it
            # goes into H rather than being taken for independent noise.
            f_ned = a - self.c.g_ned
            da = np.zeros((3, ERROR_SIZE))
            da[:, E_ATT] = -_skew(*f_ned.tolist())
            da[:, E_ACCEL_BIAS] = -_dcm(tuple(self.x[X_QUAT].tolist()))
            h_pos = np.zeros((3, ERROR_SIZE))
            h_pos[:, E_POS] = _EYE3
            h_pos -= (0.5 * d * d) * da
            h_vel = np.zeros((3, ERROR_SIZE))
            h_vel[:, E_VEL] = _EYE3
            h_vel -= d * da
        gate = self.c.gate3
        if self._update_block(X_POS, pos - self.x[X_POS], r_pos, gate, h_pos):
            self.counts[_CI['gnss_position_fused']] += 1
            self.pos_streak = 0
        else:
            self.counts[_CI['gnss_position_gated']] += 1
            self.pos_streak += 1
            if self.pos_streak >= self.params.gnss_reset_after_rejections:
                self._reset_block(X_POS, pos, r_pos)
                self.pos_streak = 0
        if self._update_block(X_VEL, vel - self.x[X_VEL], r_vel, gate, h_vel):
            self.counts[_CI['gnss_velocity_fused']] += 1
            self.vel_streak = 0
        else:
            self.counts[_CI['gnss_velocity_gated']] += 1
            self.vel_streak += 1
            if self.vel_streak >= self.params.gnss_reset_after_rejections:
                self._reset_block(X_VEL, vel, r_vel)
                self.vel_streak = 0

    def _baro(self, m: _Meas, t_node_s: float) -> None:
        (height_m,) = m.data
        x = self.x
        # Height at the node time: h(t_node) = h(t_m) + v_down * (t_m - t_node).
        height_m += float(x[X_VEL.start + 2]) * (m.t_s - t_node_s)
        down_m = float(x[X_POS.start + 2])
        if not self.baro_bias_set:
            self.baro_bias_set = True
            if self.params.baro_reference == 'first_sample':
                # the bias absorbs the whole offset (ISA vs true altitude, GNSS error)
                x = x.copy()
                x[X_BARO_BIAS] = height_m + down_m
                self.x = x
                P = self.P.copy()
                P[E_BARO_BIAS, :] = 0.0
                P[:, E_BARO_BIAS] = 0.0
                P[E_BARO_BIAS, E_BARO_BIAS] = (self.params.init_baro_bias_sigma_m ** 2
                                               + self.P[E_POS.start + 2, E_POS.start + 2])
                self.P = P
                self.counts[_CI['baro_fused']] += 1
                return
            # drop_zone: set against the reference, the sample is fused like any other
            # (the bias's prior is init_baro_bias_sigma_m from the start)
            P = self.P.copy()
            P[E_BARO_BIAS, :] = 0.0
            P[:, E_BARO_BIAS] = 0.0
            P[E_BARO_BIAS, E_BARO_BIAS] = self.params.init_baro_bias_sigma_m ** 2
            self.P = P
        y = height_m - (-down_m + float(x[X_BARO_BIAS]))
        if self._update_scalar(self.c.h_baro, y, self.params.baro_sigma_m ** 2, self.c.gate1):
            self.counts[_CI['baro_fused']] += 1
        else:
            self.counts[_CI['baro_gated']] += 1

    def _mag(self, m: _Meas) -> None:
        (field_frd_t,) = m.data
        c = self.c
        z_ned = _dcm(tuple(self.x[X_QUAT].tolist())) @ field_frd_t
        y = math.atan2(z_ned[1], z_ned[0]) - c.mag_ref_angle_rad
        y = (y + math.pi) % (2.0 * math.pi) - math.pi
        # H carries the roll/pitch coupling of the vertical field (exact linearisation of
        # the horizontal field angle); unless mag_corrects_tilt, the tilt gain is zeroed.
        frozen = None if self.params.mag_corrects_tilt else _TILT
        if self._update_scalar(c.h_mag, y, c.mag_var, c.gate1, frozen):
            self.counts[_CI['mag_fused']] += 1
        else:
            self.counts[_CI['mag_gated']] += 1


# ------------------------------------------------------------------ sample checking

def _check_imu(s) -> _Imu | None:
    t = _finite_scalar(getattr(s, 't_s', None))
    gyro = _finite_vector(getattr(s, 'angular_velocity_frd_radps', None), 3)
    accel = _finite_vector(getattr(s, 'specific_force_frd_mps2', None), 3)
    if t is None or gyro is None or accel is None:
        return None
    return _Imu(t, gyro, accel)


def _gnss_noise(s, params: NavParams):
    sig_p = _finite_vector(getattr(s, 'position_sigma_m', None), 2)
    sig_v_raw = getattr(s, 'velocity_sigma_mps', None)
    sig_v = _finite_vector(sig_v_raw, 1)
    if sig_v is not None:
        sig_v = np.repeat(sig_v, 3)
    else:
        hv = _finite_vector(sig_v_raw, 2)        # (horizontal per axis, vertical)
        sig_v = hv[[0, 0, 1]] if hv is not None else _finite_vector(sig_v_raw, 3)
    if sig_p is None or sig_v is None or np.any(sig_p < 0.0) or np.any(sig_v < 0.0):
        return None
    sh, sv = np.maximum(sig_p, params.gnss_position_sigma_floor_m)
    # time-correlated height error: the fixes of one correlation time are not independent
    inflation = 1.0 + 2.0 * params.gnss_vertical_error_time_s * params.gnss_rate_hz
    r_pos = np.diag([sh * sh, sh * sh, sv * sv * inflation])
    r_vel = np.diag(np.maximum(sig_v, params.gnss_velocity_sigma_floor_mps) ** 2)
    return r_pos, r_vel


def _check_gnss(s, params: NavParams) -> _Meas | None:
    t = _finite_scalar(getattr(s, 't_s', None))
    pos = _finite_vector(getattr(s, 'position_ned_m', None), 3)
    vel = _finite_vector(getattr(s, 'velocity_ned_mps', None), 3)
    noise = _gnss_noise(s, params)
    if t is None or pos is None or vel is None or noise is None \
            or not bool(getattr(s, 'fix', False)):
        return None
    return _Meas(t, _GNSS, (pos, vel, noise[0], noise[1], t))


def _check_baro(s, params: NavParams) -> _Meas | None:
    t = _finite_scalar(getattr(s, 't_s', None))
    p = _finite_scalar(getattr(s, 'pressure_pa', None))
    if t is None or p is None:
        return None
    try:
        altitude_m = pressure_altitude_m(p)
    except ValueError:                 # AtmosphereRangeError
        return None
    return _Meas(t, _BARO, (altitude_m - params.ground_altitude_msl_m,))


def _check_mag(s, params: NavParams) -> _Meas | None:
    t = _finite_scalar(getattr(s, 't_s', None))
    b = _finite_vector(getattr(s, 'field_frd_t', None), 3)
    if t is None or b is None:
        return None
    ratio = float(np.linalg.norm(b)) / _consts(params).earth_field_norm_t
    if abs(ratio - 1.0) > params.mag_norm_tolerance:
        return None
    return _Meas(t, _MAG, (b,))


def _extrapolate_gnss(m: _Meas, t_target_s: float, params: NavParams) -> _Meas:
    """A late fix re-stamped to ``t_target_s``: it is moved there (position + velocity
    x delay + acceleration x delay^2 / 2, velocity + acceleration x delay, with the
    filter's acceleration) when fused; the noise grows with the velocity noise, the
    filter's acceleration uncertainty (added when fused) and an unmodelled jerk."""
    pos, vel, r_pos, r_vel, epoch_s = m.data
    delay = t_target_s - epoch_s
    a = params.gnss_extrapolation_accel_sigma_mps2
    r_pos = r_pos + r_vel * delay ** 2 + _EYE3 * (0.5 * a * delay ** 2) ** 2
    r_vel = r_vel + _EYE3 * (a * delay) ** 2
    return _Meas(t_target_s, _GNSS, (pos, vel, r_pos, r_vel, epoch_s))


# ----------------------------------------------------------------------- public API

def _initial_covariance(params: NavParams, pos_var, vel_var, att_var, bg_sigma, ba_sigma,
                        baro_sigma) -> np.ndarray:
    P = np.zeros((ERROR_SIZE, ERROR_SIZE))
    P[E_POS, E_POS] = np.diag(pos_var)
    P[E_VEL, E_VEL] = np.diag(vel_var)
    P[E_ATT, E_ATT] = np.diag(att_var)
    P[E_GYRO_BIAS, E_GYRO_BIAS] = np.eye(3) * bg_sigma ** 2
    P[E_ACCEL_BIAS, E_ACCEL_BIAS] = np.eye(3) * ba_sigma ** 2
    P[E_BARO_BIAS, E_BARO_BIAS] = baro_sigma ** 2
    return P


def nav_init(params: NavParams, gnss: GnssSampleLike | None = None,
             mag: MagSampleLike | None = None, *,
             initial: NavInitialCondition | None = None) -> NavState:
    """Start the filter.

    Either from ``initial`` (known state, e.g. from the simulation truth), or from the
    first GNSS fix (position, velocity, their sigmas; the filter time starts at its
    epoch) with a level attitude and the heading of the magnetometer sample read as if
    level (``init_tilt_sigma_rad`` / ``init_heading_sigma_rad`` cover the swing).
    Without a magnetometer sample the heading is the GNSS course, with a 1 rad sigma.
    IMU samples older than the start time are ignored (counted ``imu_stale``).

    Raises:
        ValueError: neither ``initial`` nor a valid GNSS fix given.
    """
    if initial is not None:
        x = np.zeros(NOMINAL_SIZE)
        x[X_POS] = np.asarray(initial.position_ned_m, dtype=float)
        x[X_VEL] = np.asarray(initial.velocity_ned_mps, dtype=float)
        x[X_QUAT] = quat_normalize(np.asarray(initial.quat_frd_to_ned, dtype=float))
        x[X_GYRO_BIAS] = np.asarray(initial.gyro_bias_frd_radps, dtype=float)
        x[X_ACCEL_BIAS] = np.asarray(initial.accel_bias_frd_mps2, dtype=float)
        baro_set = initial.baro_bias_m is not None
        x[X_BARO_BIAS] = initial.baro_bias_m if baro_set else 0.0
        bg = (params.init_gyro_bias_sigma_radps if initial.gyro_bias_sigma_radps is None
              else initial.gyro_bias_sigma_radps)
        ba = (params.init_accel_bias_sigma_mps2 if initial.accel_bias_sigma_mps2 is None
              else initial.accel_bias_sigma_mps2)
        P = _initial_covariance(params, [initial.position_sigma_m ** 2] * 3,
                                [initial.velocity_sigma_mps ** 2] * 3,
                                [initial.attitude_sigma_rad ** 2] * 3, bg, ba,
                                params.init_baro_bias_sigma_m)
        t0 = float(initial.t_s)
    else:
        fix = _check_gnss(gnss, params) if gnss is not None else None
        if fix is None:
            raise ValueError('nav_init needs `initial` or a valid GNSS fix (finite, fix=True)')
        pos, vel, r_pos, r_vel, _ = fix.data
        mag_meas = _check_mag(mag, params) if mag is not None else None
        m_ref = params.earth_field_ned_t
        if mag_meas is not None:
            b = mag_meas.data[0]
            yaw = math.atan2(m_ref[1], m_ref[0]) - math.atan2(b[1], b[0])
            yaw_sigma = params.init_heading_sigma_rad
        else:
            yaw = math.atan2(vel[1], vel[0])
            yaw_sigma = max(params.init_heading_sigma_rad, 1.0)
        x = np.zeros(NOMINAL_SIZE)
        x[X_POS] = pos
        x[X_VEL] = vel
        x[X_QUAT] = quat_from_euler_321(0.0, 0.0, float(wrap_angle_rad(yaw)))
        baro_set = False
        tilt = params.init_tilt_sigma_rad ** 2
        P = _initial_covariance(params, np.diag(r_pos), np.diag(r_vel),
                                [tilt, tilt, yaw_sigma ** 2],
                                params.init_gyro_bias_sigma_radps,
                                params.init_accel_bias_sigma_mps2,
                                params.init_baro_bias_sigma_m)
        t0 = fix.t_s
    snap = _Filter(x, P, _ZERO_COUNTS, baro_set)
    return NavState(t_s=t0, current=snap, history=(_Node(t0, None, snap),))


def nav_estimate(state: NavState, params: NavParams) -> NavEstimate:
    """The published estimate of a filter state."""
    x, P = state.current.x, state.current.P
    imu = state.history[-1].imu
    rates = (imu.gyro_frd_radps - x[X_GYRO_BIAS]) if imu is not None else np.zeros(3)
    finite = bool(np.isfinite(x).all() and np.isfinite(P).all())
    sigma_h = math.sqrt(max(0.0, 0.5 * (P[0, 0] + P[1, 1]))) if finite else math.inf
    return NavEstimate(
        t_s=state.t_s,
        position_ned_m=x[X_POS].copy(),
        velocity_ned_mps=x[X_VEL].copy(),
        quat_frd_to_ned=x[X_QUAT].copy(),
        rates_frd_radps=rates,
        heading_rad=yaw_from_quat_rad(x[X_QUAT]) if finite else math.nan,
        covariance=P[E_NAV, E_NAV].copy(),
        valid=finite and sigma_h <= params.valid_position_sigma_max_m,
    )


def nav_step(state: NavState, samples: NavSamples | Sequence[Sequence],
             params: NavParams) -> tuple[NavState, NavEstimate]:
    """Fuse everything that arrived since the last step.

    Args:
        state: from ``nav_init`` or the previous ``nav_step``.
        samples: ``(imu, gnss, baro, mag)`` lists (``NavSamples``), any order inside a
            list.  The filter time advances to the newest IMU sample; the other samples
            are fused at their own time stamps (late ones by rewind and replay).
        params: the same ``NavParams`` every step.

    Returns:
        The new state and its ``NavEstimate`` (stamped with the newest IMU time).
    """
    imu_in, gnss_in, baro_in, mag_in = (tuple(s) for s in samples)
    ingest = list(state.ingest_counts)
    history = list(state.history)
    n_old = len(history)
    t_newest = history[-1].t_s

    # New IMU samples become new (not yet propagated) nodes.
    checked = []
    for s in imu_in:
        imu = _check_imu(s)
        if imu is None:
            ingest[_CI['imu_invalid']] += 1
        else:
            checked.append(imu)
    checked.sort(key=lambda s: s.t_s)
    new_nodes: list[tuple[float, _Imu]] = []
    started = history[-1].imu is not None           # an IMU sample was used already
    for imu in checked:
        if imu.t_s > (new_nodes[-1][0] if new_nodes else t_newest):
            new_nodes.append((imu.t_s, imu))
        elif not started and not new_nodes:
            ingest[_CI['imu_stale']] += 1            # at or before the initial epoch
        else:
            ingest[_CI['imu_invalid']] += 1          # duplicate or out of order
    times = [n.t_s for n in history] + [t for t, _ in new_nodes]
    t_latest = times[-1]

    # Check the measurements and give each one its node.
    extra: dict[int, list[_Meas]] = {}
    for items, check, kind in ((gnss_in, _check_gnss, 'gnss'),
                               (baro_in, _check_baro, 'baro'),
                               (mag_in, _check_mag, 'mag')):
        for s in items:
            m = check(s, params)
            if m is None:
                ingest[_CI[f'{kind}_invalid']] += 1
                continue
            idx = bisect.bisect_right(times, m.t_s) - 1
            if kind == 'gnss' and (idx < 0 or (
                    idx < n_old - 1 and params.gnss_latency_handling == 'extrapolate')):
                if m.t_s < t_latest - params.gnss_max_age_s:
                    ingest[_CI['gnss_stale']] += 1
                    continue
                m = _extrapolate_gnss(m, t_latest, params)
                idx = len(times) - 1
                ingest[_CI['gnss_extrapolated']] += 1
            elif idx < 0:
                ingest[_CI[f'{kind}_stale']] += 1
                continue
            extra.setdefault(idx, []).append(m)

    first = min(min(extra, default=len(times)), n_old if new_nodes else len(times))
    if first >= len(times):          # nothing new at all
        new_state = dataclasses.replace(state, ingest_counts=tuple(ingest))
        return new_state, nav_estimate(new_state, params)

    # Rewind to node `first` (or continue from the current state) and replay forward.
    if first < n_old:
        work = _Work(history[first].pre, params)
    else:
        work = _Work(state.current, params)
    nodes: list[_Node] = history[:first]
    for j in range(first, len(times)):
        if j < n_old:
            old = history[j]
            t_j, imu_j = old.t_s, old.imu
            old_meas = old.meas
        else:
            t_j, imu_j = new_nodes[j - n_old]
            old_meas = ()
        if j == first and j < n_old:
            pre = old.pre
        else:
            prev = nodes[-1]
            work.predict(prev.imu, imu_j, t_j - prev.t_s)
            pre = work.snapshot()
        meas = old_meas
        if j in extra:
            meas = tuple(sorted(old_meas + tuple(extra[j]), key=lambda m: (m.t_s, m.kind)))
        for m in meas:
            work.apply(m, t_j)
        nodes.append(_Node(t_j, imu_j, pre, meas))

    # Keep the checkpoints of the last `history_s` (plus the one just before).
    t_cut = t_latest - params.history_s
    keep = max(0, bisect.bisect_left(times, t_cut) - 1)      # times[j] is nodes[j].t_s
    new_state = NavState(t_s=t_latest, current=work.snapshot(), history=tuple(nodes[keep:]),
                         ingest_counts=tuple(ingest))
    return new_state, nav_estimate(new_state, params)
