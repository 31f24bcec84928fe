"""Navigation filter on the main synthetic flight (conftest ``main_run``).

300 s: straight, a full (360 deg) 6 deg/s turn (40-103 s), straight, a full turn the
other way (160-223 s), straight; +-10 deg pitch swing at 0.3 Hz throughout; 5 m/s wind.
Sensors: gyro 0.005 rad/s/sqrt(Hz) (0.05 rad/s per 100 Hz sample) with a 0.01 rad/s
bias per axis, accelerometer 0.02 m/s^2/sqrt(Hz) with a bias, GNSS 1.5 m horizontal /
3 m vertical / 0.1 m/s delivered 0.1 s after its epoch, baro 0.5 m with a 2 m bias
drifting 0.01 m/s, magnetometer 2 % of |B| per axis.  The filter starts from the first
fix, the magnetometer and a level attitude.

Statistics are taken from t = 30 s (after the initial convergence) to the end.
Tolerances: horizontal position RMS < 2 m, velocity RMS < 0.2 m/s, heading RMS < 3 deg;
mean NEES within [0.3, 3] x its dimension.
"""

import math

import numpy as np

T_EVAL_S = 30.0


def _nees(err: np.ndarray, cov: np.ndarray) -> np.ndarray:
    return np.einsum('ni,nij,nj->n', err, np.linalg.inv(cov), err)


def test_rms_errors_within_tolerance(main_run, sim):
    w = main_run.window(T_EVAL_S)
    pos = main_run.position_error_m()[w]
    vel = main_run.velocity_error_mps()[w]
    head = main_run.heading_error_rad()[w]
    horizontal_m = sim.rms(np.linalg.norm(pos[:, :2], axis=1))
    vertical_m = sim.rms(pos[:, 2])
    velocity_mps = sim.rms(np.linalg.norm(vel, axis=1))
    heading_deg = math.degrees(sim.rms(head))
    assert horizontal_m < 2.0, horizontal_m
    assert vertical_m < 1.5, vertical_m
    assert velocity_mps < 0.2, velocity_mps
    assert heading_deg < 3.0, heading_deg
    # Through the turns too (the hardest part for heading and velocity).
    turns = main_run.window(40.0, 103.0) | main_run.window(160.0, 223.0)
    assert math.degrees(sim.rms(main_run.heading_error_rad()[turns])) < 3.0
    assert sim.rms(np.linalg.norm(main_run.velocity_error_mps()[turns], axis=1)) < 0.2


def test_covariance_is_consistent(main_run):
    """Mean NEES within [0.3, 3] x dimension (position, velocity, attitude, heading)."""
    w = main_run.window(T_EVAL_S)
    cov = main_run.covariance[w]
    checks = {
        'position': (_nees(main_run.position_error_m()[w], cov[:, 0:3, 0:3]), 3),
        'velocity': (_nees(main_run.velocity_error_mps()[w], cov[:, 3:6, 3:6]), 3),
        'attitude': (_nees(main_run.attitude_error_ned_rad()[w], cov[:, 6:9, 6:9]), 3),
        'heading': (main_run.heading_error_rad()[w] ** 2 / cov[:, 8, 8], 1),
    }
    for name, (nees, dim) in checks.items():
        mean = float(np.mean(nees))
        assert 0.3 * dim <= mean <= 3.0 * dim, (name, mean)


def test_covariance_symmetric_positive_definite(main_run):
    cov = main_run.covariance
    assert np.array_equal(cov, np.transpose(cov, (0, 2, 1)))
    assert np.min(np.linalg.eigvalsh(cov)) > 0.0
    assert main_run.min_eig_full > 0.0          # full 16 x 16, sampled once a second
    full = main_run.final_state.error_covariance
    assert np.array_equal(full, full.T)
    assert np.linalg.eigvalsh(full)[0] > 0.0


def test_gyro_bias_estimated_within_20_percent_after_120_s(main_run, sim):
    truth = np.array(sim.MAIN_SENSORS.gyro_bias_frd_radps)          # 0.01 rad/s per axis
    k = int(np.searchsorted(main_run.t_s, 120.0))
    err = main_run.gyro_bias_frd_radps[k] - truth
    assert np.all(np.abs(err) < 0.2 * np.abs(truth)), err
    # ... and stays near it (roll / pitch bias wander in the straight legs: up to ~22 %).
    late = main_run.gyro_bias_frd_radps[main_run.window(120.0)] - truth
    assert sim.rms(late) < 0.15 * 0.01
    assert np.max(np.abs(late)) < 0.3 * 0.01


def test_baro_bias_tracks_the_drift(main_run, sim):
    s = sim.MAIN_SENSORS
    state = main_run.final_state
    truth_bias_m = s.baro_bias0_m + s.baro_drift_mps * state.t_s     # 5 m at 300 s
    assert abs(state.baro_bias_m - truth_bias_m) < 1.0


def test_every_sample_used_nothing_gated(main_run):
    c = main_run.final_state.counters
    assert c.imu_used == 30000 and c.imu_invalid == 0
    assert c.gnss_position_fused == 1499 and c.gnss_velocity_fused == 1499   # all after the first
    assert c.gnss_position_gated == 0 and c.gnss_velocity_gated == 0
    assert c.baro_fused == 7500 and c.baro_gated == 0
    assert c.mag_gated <= 5 and c.mag_fused + c.mag_gated == 15000   # 99.99 % gate
    assert c.gnss_extrapolated == 0 and c.gnss_stale == 0                 # all replayed
    assert np.all(main_run.valid)


def test_wind_from_nav_chain(main_run, sim):
    """Wind estimator fed by the navigation output (heading + velocity) at 50 Hz."""
    winds = main_run.winds
    t = np.array([w.t_s for w in winds])
    wind_truth = np.array(sim.MAIN_FLIGHT.wind_ned_mps[:2])
    conv = np.array([w.converged for w in winds])
    assert not conv[t < 40.0].any()                                  # no turn yet
    after = (t >= 103.0)                                             # first full turn done
    assert conv[after].mean() > 0.9
    err = np.array([np.linalg.norm(w.wind_ned_mps[:2] - wind_truth) for w in winds])
    airspeed = np.array([w.airspeed_mps for w in winds])
    assert np.max(err[after]) < 1.0, np.max(err[after])
    assert np.max(np.abs(airspeed[after] - sim.MAIN_FLIGHT.airspeed_mps)) < 0.5
    assert all(w.wind_ned_mps[2] == 0.0 for w in winds)
