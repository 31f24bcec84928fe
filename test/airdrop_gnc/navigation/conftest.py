"""Synthetic flight truth, sensor samples and a filter harness for the navigation tests.

Truth: a payload gliding at constant horizontal airspeed in a steady wind, descending at
a constant rate, straight legs and steady coordinated turns (turn rate ramped in and out
with a raised cosine, bank = atan(V r / g)), optionally a pitch swing.  The attitude,
body rates and specific force are derived analytically from the same heading history,
so the IMU is kinematically consistent with the position and velocity truth.

Sensors: IMU 100 Hz, GNSS 5 Hz (delivered ``gnss_delay_s`` after its epoch, optional
outage), baro 25 Hz (ISA pressure of the true MSL altitude + drifting bias + noise),
magnetometer 50 Hz.  All noise from one seeded generator: same spec, same samples.

The harness calls ``nav_step`` at 50 Hz with whatever was delivered in the last 20 ms.
"""

from __future__ import annotations

import math
import types
from dataclasses import dataclass, field

import numpy as np
import pytest

from airdrop_sim.environment import isa
from airdrop_gnc.navigation import (
    NavParams, NavSamples, WindParams, nav_init, nav_step, wind_init, wind_inputs_from_nav,
    wind_step)
from airdrop_gnc.navigation.rotations import quat_from_euler_321, wrap_angle_rad

G_MPS2 = 9.80665
IMU_DT_S = 0.01
EARTH_FIELD_NED_T = np.array([2.0e-5, 0.0, 4.5e-5])


# ----------------------------------------------------------------- sample records

@dataclass(frozen=True)
class Imu:
    t_s: float
    angular_velocity_frd_radps: np.ndarray
    specific_force_frd_mps2: np.ndarray


@dataclass(frozen=True)
class Gnss:
    t_s: float
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    position_sigma_m: tuple
    velocity_sigma_mps: float
    fix: bool = True


@dataclass(frozen=True)
class Baro:
    t_s: float
    pressure_pa: float
    temperature_k: float


@dataclass(frozen=True)
class Mag:
    t_s: float
    field_frd_t: np.ndarray


# ------------------------------------------------------------------------- truth

DEG = math.pi / 180.0
TURN_RATE_RADPS = 6.0 * DEG
# (start, end, rate).  With the 3 s raised-cosine ramps a turn of 63 s is 360 deg:
# straight, a full right turn, straight, a full left turn, straight.
DEFAULT_TURNS = ((40.0, 103.0, TURN_RATE_RADPS), (160.0, 223.0, -TURN_RATE_RADPS))


@dataclass(frozen=True)
class FlightSpec:
    duration_s: float = 300.0
    airspeed_mps: float = 15.0                    # horizontal, air-relative
    wind_ned_mps: tuple = (3.0, 4.0, 0.0)         # 5 m/s
    descent_mps: float = 4.0
    heading0_rad: float = 0.3
    height0_m: float = 1500.0
    turns: tuple = DEFAULT_TURNS
    turn_ramp_s: float = 3.0
    swing_pitch_amp_rad: float = 0.0
    swing_hz: float = 0.3


@dataclass(frozen=True)
class SensorSpec:
    seed: int = 1
    gyro_noise_radps_rthz: float = 0.005
    accel_noise_mps2_rthz: float = 0.02
    gyro_bias_frd_radps: tuple = (0.0, 0.0, 0.0)
    accel_bias_frd_mps2: tuple = (0.0, 0.0, 0.0)
    gnss_position_sigma_m: tuple = (1.5, 3.0)
    gnss_velocity_sigma_mps: float = 0.1
    gnss_delay_s: float = 0.0
    gnss_stamp_at_delivery: bool = False          # a broken receiver driver (negative control)
    gnss_outage_s: tuple | None = None            # (start, end): no fixes with epoch inside
    gnss_height_offset_m: float = 0.0             # a height error held over the flight (the
                                                  # correlated error of a receiver, at its worst)
    baro_sigma_m: float = 0.5
    baro_bias0_m: float = 2.0
    baro_drift_mps: float = 0.01
    mag_noise_fraction: float = 0.02
    ground_altitude_msl_m: float = 500.0


def _turn_rate(t: np.ndarray, spec: FlightSpec) -> tuple[np.ndarray, np.ndarray]:
    """Heading rate and its derivative: raised-cosine ramps in and out of each turn."""
    r = np.zeros_like(t)
    rdot = np.zeros_like(t)
    T = spec.turn_ramp_s
    for t0, t1, rate in spec.turns:
        up = (t >= t0) & (t < t0 + T)
        flat = (t >= t0 + T) & (t < t1 - T)
        down = (t >= t1 - T) & (t < t1)
        u = (t[up] - t0) / T
        r[up] += rate * 0.5 * (1 - np.cos(math.pi * u))
        rdot[up] += rate * 0.5 * math.pi / T * np.sin(math.pi * u)
        r[flat] += rate
        u = (t[down] - (t1 - T)) / T
        r[down] += rate * 0.5 * (1 + np.cos(math.pi * u))
        rdot[down] -= rate * 0.5 * math.pi / T * np.sin(math.pi * u)
    return r, rdot


@dataclass(frozen=True)
class Truth:
    t_s: np.ndarray               # IMU grid
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    quat: np.ndarray
    rates_frd_radps: np.ndarray
    specific_force_frd_mps2: np.ndarray
    heading_rad: np.ndarray
    spec: FlightSpec

    def index(self, t_s) -> np.ndarray:
        return np.rint(np.asarray(t_s) / IMU_DT_S).astype(int)


def make_truth(spec: FlightSpec) -> Truth:
    n = int(round(spec.duration_s / IMU_DT_S)) + 1
    sub = 10                                          # 1 kHz grid for the integrals
    tf = np.arange((n - 1) * sub + 1) * (IMU_DT_S / sub)
    rf, _ = _turn_rate(tf, spec)
    psi_f = spec.heading0_rad + np.concatenate(
        [[0.0], np.cumsum(0.5 * (rf[1:] + rf[:-1]) * np.diff(tf))])
    wind = np.asarray(spec.wind_ned_mps, dtype=float)
    vn_f = wind[0] + spec.airspeed_mps * np.cos(psi_f)
    ve_f = wind[1] + spec.airspeed_mps * np.sin(psi_f)
    dt_f = IMU_DT_S / sub
    pn_f = np.concatenate([[0.0], np.cumsum(0.5 * (vn_f[1:] + vn_f[:-1]) * dt_f)])
    pe_f = np.concatenate([[0.0], np.cumsum(0.5 * (ve_f[1:] + ve_f[:-1]) * dt_f)])

    t = tf[::sub]
    psi = psi_f[::sub]
    r, rdot = _turn_rate(t, spec)
    V = spec.airspeed_mps
    pos = np.column_stack([pn_f[::sub], pe_f[::sub], -spec.height0_m + spec.descent_mps * t])
    vel = np.column_stack([vn_f[::sub], ve_f[::sub], np.full(n, spec.descent_mps)])
    acc = np.column_stack([-V * r * np.sin(psi), V * r * np.cos(psi), np.zeros(n)])

    phi = np.arctan(V * r / G_MPS2)
    phidot = (V * rdot / G_MPS2) / (1.0 + (V * r / G_MPS2) ** 2)
    w_s = 2 * math.pi * spec.swing_hz
    theta = spec.swing_pitch_amp_rad * np.sin(w_s * t)
    thetadot = spec.swing_pitch_amp_rad * w_s * np.cos(w_s * t)
    p = phidot - r * np.sin(theta)
    q = thetadot * np.cos(phi) + r * np.sin(phi) * np.cos(theta)
    rb = -thetadot * np.sin(phi) + r * np.cos(phi) * np.cos(theta)

    quat = np.array([quat_from_euler_321(a, b, c) for a, b, c in zip(phi, theta, psi)])
    g = np.array([0.0, 0.0, G_MPS2])
    f_b = np.empty((n, 3))
    for k in range(n):
        R = _dcm(quat[k])
        f_b[k] = R.T @ (acc[k] - g)
    return Truth(t, pos, vel, quat, np.column_stack([p, q, rb]), f_b,
                 np.asarray(wrap_angle_rad(psi)), spec)


def _qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return np.array([aw * bw - ax * bx - ay * by - az * bz,
                     aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw])


def _dcm(q):
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


# ----------------------------------------------------------------------- sensors

@dataclass(frozen=True)
class SensorStream:
    """Samples with their delivery times, sorted by delivery."""

    imu: list
    gnss: list
    gnss_delivery_s: np.ndarray
    baro: list
    mag: list


def make_sensors(truth: Truth, spec: SensorSpec) -> SensorStream:
    rng = np.random.default_rng(spec.seed)
    n = len(truth.t_s)
    rate = 1.0 / IMU_DT_S
    gyro = (truth.rates_frd_radps + np.asarray(spec.gyro_bias_frd_radps)
            + rng.standard_normal((n, 3)) * spec.gyro_noise_radps_rthz * math.sqrt(rate))
    accel = (truth.specific_force_frd_mps2 + np.asarray(spec.accel_bias_frd_mps2)
             + rng.standard_normal((n, 3)) * spec.accel_noise_mps2_rthz * math.sqrt(rate))
    imu = [Imu(k * IMU_DT_S, gyro[k], accel[k]) for k in range(n)]

    gnss, delivery = [], []
    sh, sv = spec.gnss_position_sigma_m
    for k in range(0, n, 20):
        t = k * IMU_DT_S
        if spec.gnss_outage_s is not None and spec.gnss_outage_s[0] <= t < spec.gnss_outage_s[1]:
            continue
        pos = (truth.position_ned_m[k] + rng.standard_normal(3) * np.array([sh, sh, sv])
               - np.array([0.0, 0.0, spec.gnss_height_offset_m]))
        vel = truth.velocity_ned_mps[k] + rng.standard_normal(3) * spec.gnss_velocity_sigma_mps
        stamp = t + spec.gnss_delay_s if spec.gnss_stamp_at_delivery else t
        gnss.append(Gnss(stamp, pos, vel, (sh, sv), spec.gnss_velocity_sigma_mps))
        delivery.append(t + spec.gnss_delay_s)

    baro = []
    for k in range(0, n, 4):
        t = k * IMU_DT_S
        alt = (spec.ground_altitude_msl_m - truth.position_ned_m[k, 2] + spec.baro_bias0_m
               + spec.baro_drift_mps * t + rng.standard_normal() * spec.baro_sigma_m)
        air = isa(alt)
        baro.append(Baro(t, air.pressure_pa, air.temperature_k))

    mag = []
    sigma_b = spec.mag_noise_fraction * float(np.linalg.norm(EARTH_FIELD_NED_T))
    for k in range(0, n, 2):
        b = _dcm(truth.quat[k]).T @ EARTH_FIELD_NED_T + rng.standard_normal(3) * sigma_b
        mag.append(Mag(k * IMU_DT_S, b))
    return SensorStream(imu, gnss, np.array(delivery), baro, mag)


def nav_params_for(spec: SensorSpec, **overrides) -> NavParams:
    """Filter parameters matched to the sensor spec."""
    base = dict(
        ground_altitude_msl_m=spec.ground_altitude_msl_m,
        earth_field_ned_t=tuple(EARTH_FIELD_NED_T),
        gyro_noise_radps_rthz=spec.gyro_noise_radps_rthz,
        accel_noise_mps2_rthz=spec.accel_noise_mps2_rthz,
        baro_sigma_m=spec.baro_sigma_m,
        mag_sigma_t=spec.mag_noise_fraction * float(np.linalg.norm(EARTH_FIELD_NED_T)),
    )
    base.update(overrides)
    return NavParams(**base)


# ------------------------------------------------------------------------ harness

@dataclass
class Run:
    """Filter outputs at every 50 Hz call, with the truth at the same times."""

    t_s: np.ndarray
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    heading_rad: np.ndarray
    quat: np.ndarray
    covariance: np.ndarray              # (N, 9, 9)
    valid: np.ndarray
    gyro_bias_frd_radps: np.ndarray
    truth_position_ned_m: np.ndarray
    truth_velocity_ned_mps: np.ndarray
    truth_heading_rad: np.ndarray
    truth_quat: np.ndarray
    final_state: object
    estimates: list
    winds: list = field(default_factory=list)
    min_eig_full: float = math.inf

    def position_error_m(self) -> np.ndarray:
        return self.position_ned_m - self.truth_position_ned_m

    def velocity_error_mps(self) -> np.ndarray:
        return self.velocity_ned_mps - self.truth_velocity_ned_mps

    def heading_error_rad(self) -> np.ndarray:
        return np.asarray(wrap_angle_rad(self.heading_rad - self.truth_heading_rad))

    def attitude_error_ned_rad(self) -> np.ndarray:
        """Rotation vector of q_true * q_est^-1 (the filter's global attitude error)."""
        out = np.empty((len(self.t_s), 3))
        for i, (qt, qe) in enumerate(zip(self.truth_quat, self.quat)):
            d = _qmul(qt, qe * np.array([1.0, -1.0, -1.0, -1.0]))
            d = d if d[0] >= 0 else -d
            s = np.linalg.norm(d[1:])
            out[i] = d[1:] * (2.0 * math.atan2(s, d[0]) / s if s > 1e-12 else 2.0)
        return out

    def window(self, t0: float, t1: float = math.inf) -> np.ndarray:
        return (self.t_s >= t0) & (self.t_s < t1)


def run_filter(truth: Truth, sensors: SensorStream, params: NavParams, *,
               duration_s: float | None = None, wind_params: WindParams | None = None,
               tamper=None, keep_estimates: bool = False, initial=None) -> Run:
    """Drive the filter at 50 Hz.  ``tamper(call_index, samples) -> samples`` may inject
    faults.  The first GNSS fix (with the magnetometer sample of its epoch) starts it,
    or ``initial`` (a NavInitialCondition)."""
    duration_s = truth.spec.duration_s if duration_s is None else duration_s
    t_imu = np.array([s.t_s for s in sensors.imu])
    t_baro = np.array([s.t_s for s in sensors.baro])
    t_mag = np.array([s.t_s for s in sensors.mag])
    if initial is None:
        first = sensors.gnss[0]
        k_deliver = int(math.ceil(sensors.gnss_delivery_s[0] / 0.02 - 1e-9))
        mag0 = sensors.mag[int(np.searchsorted(t_mag, first.t_s))]
        state = nav_init(params, gnss=first, mag=mag0)
        # The caller kept the IMU/baro/mag samples since the fix's epoch: the first
        # step gets them.
        t_prev = first.t_s + 1e-9
        d_prev = sensors.gnss_delivery_s[0] + 1e-9
    else:
        state = nav_init(params, initial=initial)
        k_deliver = int(math.ceil(initial.t_s / 0.02 - 1e-9)) + 1
        t_prev = d_prev = initial.t_s + 1e-9
    wstate = wind_init(wind_params, 0.0) if wind_params is not None else None
    rows = []
    estimates, winds = [], []
    n_calls = int(round(duration_s / 0.02))
    min_eig = math.inf
    for i in range(k_deliver, n_calls + 1):
        t_c = i * 0.02 + 1e-9
        sl = slice(np.searchsorted(t_imu, t_prev), np.searchsorted(t_imu, t_c))
        samples = NavSamples(
            imu=sensors.imu[sl],
            gnss=sensors.gnss[np.searchsorted(sensors.gnss_delivery_s, d_prev):
                              np.searchsorted(sensors.gnss_delivery_s, t_c)],
            baro=sensors.baro[np.searchsorted(t_baro, t_prev):np.searchsorted(t_baro, t_c)],
            mag=sensors.mag[np.searchsorted(t_mag, t_prev):np.searchsorted(t_mag, t_c)])
        d_prev = max(t_c, d_prev)
        t_prev = max(t_c, t_prev)
        if tamper is not None:
            samples = tamper(i, samples)
        state, est = nav_step(state, samples, params)
        if wstate is not None:
            wstate, west = wind_step(wstate, wind_inputs_from_nav(est), wind_params,
                                     est.t_s - wstate.t_s)
            winds.append(west)
        if keep_estimates:
            estimates.append(est)
        if i % 50 == 0:
            min_eig = min(min_eig, float(np.linalg.eigvalsh(state.current.P)[0]))
        rows.append((est.t_s, est.position_ned_m, est.velocity_ned_mps, est.heading_rad,
                     est.covariance, est.valid, state.gyro_bias_frd_radps,
                     est.quat_frd_to_ned))
    t = np.array([r[0] for r in rows])
    k = truth.index(t)
    return Run(
        t_s=t,
        position_ned_m=np.array([r[1] for r in rows]),
        velocity_ned_mps=np.array([r[2] for r in rows]),
        heading_rad=np.array([r[3] for r in rows]),
        quat=np.array([r[7] for r in rows]),
        covariance=np.array([r[4] for r in rows]),
        valid=np.array([r[5] for r in rows]),
        gyro_bias_frd_radps=np.array([r[6] for r in rows]),
        truth_position_ned_m=truth.position_ned_m[k],
        truth_velocity_ned_mps=truth.velocity_ned_mps[k],
        truth_heading_rad=truth.heading_rad[k],
        truth_quat=truth.quat[k],
        final_state=state,
        estimates=estimates,
        winds=winds,
        min_eig_full=min_eig,
    )


def rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x))))


# ----------------------------------------------------------------------- fixtures

MAIN_FLIGHT = FlightSpec(swing_pitch_amp_rad=10.0 * DEG)
MAIN_SENSORS = SensorSpec(seed=7, gyro_bias_frd_radps=(0.01, -0.01, 0.01),
                          accel_bias_frd_mps2=(0.05, -0.04, 0.08), gnss_delay_s=0.1)


@pytest.fixture(scope='session')
def main_truth() -> Truth:
    return make_truth(MAIN_FLIGHT)


@pytest.fixture(scope='session')
def main_run(main_truth) -> Run:
    """300 s, two full turns (40-103 s right, 160-223 s left), +-10 deg pitch swing at
    0.3 Hz, biased noisy IMU, GNSS 1.5 m / 3 m / 0.1 m/s delivered 0.1 s late, drifting
    baro, 2 % magnetometer; the wind filter runs on the navigation output."""
    sensors = make_sensors(main_truth, MAIN_SENSORS)
    return run_filter(main_truth, sensors, nav_params_for(MAIN_SENSORS),
                      wind_params=WindParams())


@pytest.fixture(scope='session')
def calm_truth() -> Truth:
    """120 s without swing: one full (360 deg) turn from 30 s to 93 s."""
    return make_truth(FlightSpec(duration_s=120.0, turns=((30.0, 93.0, TURN_RATE_RADPS),)))


@pytest.fixture(scope='session')
def sim() -> types.SimpleNamespace:
    """The generator and harness, for tests (test modules cannot import conftest)."""
    return types.SimpleNamespace(
        Baro=Baro, FlightSpec=FlightSpec, Gnss=Gnss, Imu=Imu, Mag=Mag, SensorSpec=SensorSpec,
        DEG=DEG, EARTH_FIELD_NED_T=EARTH_FIELD_NED_T, TURN_RATE_RADPS=TURN_RATE_RADPS,
        MAIN_FLIGHT=MAIN_FLIGHT, MAIN_SENSORS=MAIN_SENSORS,
        make_truth=make_truth, make_sensors=make_sensors, nav_params_for=nav_params_for,
        run_filter=run_filter, rms=rms)
