"""GNSS outage, invalid samples, outliers, IMU gaps."""

import math
from dataclasses import replace

import numpy as np
import pytest

from airdrop_gnc.navigation import NavSamples

OUTAGE_S = (60.0, 70.0)


@pytest.fixture(scope='module')
def outage_runs(sim):
    """100 s flight, swing, a turn 30-90 s; GNSS lost for 10 s (60-70 s) mid-turn."""
    truth = sim.make_truth(sim.FlightSpec(duration_s=100.0, swing_pitch_amp_rad=10 * sim.DEG,
                                          turns=((30.0, 90.0, sim.TURN_RATE_RADPS),)))
    spec = replace(sim.MAIN_SENSORS, seed=11, gnss_outage_s=OUTAGE_S)
    params = sim.nav_params_for(spec)
    return sim.run_filter(truth, sim.make_sensors(truth, spec), params)


def _sigma_h(run, k):
    return math.sqrt(0.5 * (run.covariance[k, 0, 0] + run.covariance[k, 1, 1]))


def test_outage_coasts_with_growing_covariance_and_recovers(outage_runs, sim):
    run = outage_runs
    err_h = np.linalg.norm(run.position_error_m()[:, :2], axis=1)
    t0, t1 = OUTAGE_S
    k_before = int(np.searchsorted(run.t_s, t0)) - 1
    k_end = int(np.searchsorted(run.t_s, t1 + 0.1)) - 1       # last output before the next fix
    before = run.window(t0 - 10.0, t0)
    during = run.window(t0, t1 + 0.1)
    # Error grows but stays bounded.
    assert np.max(err_h[during]) < 20.0, np.max(err_h[during])
    assert np.max(err_h[during]) > 2.0 * sim.rms(err_h[before])
    # Covariance grows monotonically during the outage (checked once a second) ...
    sig = np.array([_sigma_h(run, k) for k in range(k_before, k_end + 1, 50)])
    assert np.all(np.diff(sig) > 0.0)
    assert _sigma_h(run, k_end) > 5.0 * _sigma_h(run, k_before)
    # ... and bounds the error (3 sigma) while coasting.
    for k in np.flatnonzero(during):
        assert err_h[k] < 3.0 * math.sqrt(2.0) * _sigma_h(run, k) + 0.5
    # Baro keeps the vertical channel.
    assert np.max(np.abs(run.position_error_m()[during, 2])) < 2.0
    # Recovery: the first fix after the outage is accepted; within 3 s error and sigma
    # are back to their pre-outage level.
    after = run.window(t1 + 3.0, t1 + 10.0)
    assert np.max(err_h[after]) < max(1.5, 2.0 * np.max(err_h[before]))
    k3 = int(np.searchsorted(run.t_s, t1 + 3.0))
    assert _sigma_h(run, k3) < 0.3 * _sigma_h(run, k_end)
    print(f'outage: max horizontal error {np.max(err_h[during]):.2f} m, sigma_h '
          f'{_sigma_h(run, k_before):.2f} -> {_sigma_h(run, k_end):.2f} -> '
          f'{_sigma_h(run, k3):.2f} m (3 s after), error 3-10 s after '
          f'{np.max(err_h[after]):.2f} m')
    c = run.final_state.counters
    assert c.gnss_position_gated == 0 and c.gnss_resets == 0
    # Epochs 0..100 s at 5 Hz (501), minus 50 lost, minus the first (init) and the last
    # (delivered after the end).
    assert c.gnss_position_fused == 501 - 50 - 2
    assert np.all(run.valid)


@pytest.fixture(scope='module')
def short_flight(sim):
    truth = sim.make_truth(sim.FlightSpec(duration_s=40.0, swing_pitch_amp_rad=10 * sim.DEG,
                                          turns=((15.0, 75.0, sim.TURN_RATE_RADPS),)))
    spec = replace(sim.MAIN_SENSORS, seed=5)
    return truth, sim.make_sensors(truth, spec), sim.nav_params_for(spec)


@pytest.fixture(scope='module')
def clean_short(sim, short_flight):
    return sim.run_filter(*short_flight)


def _nan_like(sample, **fields):
    return replace(sample, **fields)


def test_nan_samples_rejected_and_counted(sim, short_flight, clean_short):
    truth, sensors, params = short_flight
    nan3 = np.full(3, np.nan)
    hits = {'imu': 0, 'gnss': 0, 'baro': 0, 'mag': 0, 'nofix': 0}

    def tamper(i, s: NavSamples) -> NavSamples:
        if i == 1000 and s.imu:                        # t = 20 s
            hits['imu'] += 1
            s = s._replace(imu=[_nan_like(s.imu[0], angular_velocity_frd_radps=nan3)]
                           + list(s.imu[1:]))
        if 1001 <= i < 1050 and s.gnss:
            if hits['gnss'] == 0:
                hits['gnss'] += 1
                s = s._replace(gnss=[_nan_like(s.gnss[0], position_ned_m=nan3)])
            elif hits['nofix'] == 0:
                hits['nofix'] += 1
                s = s._replace(gnss=[_nan_like(s.gnss[0], fix=False)])
        if i == 1100 and s.baro:
            hits['baro'] += 1
            s = s._replace(baro=[_nan_like(s.baro[0], pressure_pa=math.nan)])
        if i == 1200 and s.mag:
            hits['mag'] += 1
            s = s._replace(mag=[_nan_like(s.mag[0], field_frd_t=nan3)])
        return s

    run = sim.run_filter(truth, sensors, params, tamper=tamper)
    assert hits == {'imu': 1, 'gnss': 1, 'baro': 1, 'mag': 1, 'nofix': 1}
    c, c0 = run.final_state.counters, clean_short.final_state.counters
    assert c.imu_invalid == 1 and c.imu_used == c0.imu_used - 1
    assert c.gnss_invalid == 2                                     # NaN + no fix
    assert c.gnss_position_fused == c0.gnss_position_fused - 2
    assert c.baro_invalid == 1 and c.baro_fused == c0.baro_fused - 1
    assert c.mag_invalid == 1 and c.mag_fused + c.mag_gated == c0.mag_fused + c0.mag_gated - 1
    assert np.all(np.isfinite(run.position_ned_m)) and np.all(np.isfinite(run.covariance))
    err = np.linalg.norm(run.position_error_m() - clean_short.position_error_m(), axis=1)
    assert np.max(err) < 0.5          # losing a few samples changes almost nothing


def test_gnss_outlier_rejected_by_gate(sim, short_flight, clean_short):
    truth, sensors, params = short_flight
    jumped = []

    def tamper(i, s: NavSamples) -> NavSamples:
        if i >= 1000 and s.gnss and not jumped:
            jumped.append(s.gnss[0].t_s)
            g = s.gnss[0]
            s = s._replace(gnss=[replace(g, position_ned_m=g.position_ned_m
                                         + np.array([100.0, 0.0, 0.0]))])
        return s

    run = sim.run_filter(truth, sensors, params, tamper=tamper)
    c = run.final_state.counters
    assert c.gnss_position_gated == 1 and c.gnss_resets == 0
    assert c.gnss_velocity_fused == clean_short.final_state.counters.gnss_velocity_fused
    err_h = np.linalg.norm(run.position_error_m()[:, :2], axis=1)
    assert np.max(err_h[run.window(jumped[0])]) < 2.0


def test_persistent_gnss_jump_resets_position(sim, short_flight):
    """A lasting 100 m offset (a datum change) is rejected 25 times, then adopted."""
    truth, sensors, params = short_flight
    offset = np.array([100.0, 0.0, 0.0])

    def tamper(i, s: NavSamples) -> NavSamples:
        if i >= 1000 and s.gnss:
            s = s._replace(gnss=[replace(g, position_ned_m=g.position_ned_m + offset)
                                 for g in s.gnss])
        return s

    run = sim.run_filter(truth, sensors, params, tamper=tamper)
    c = run.final_state.counters
    assert c.gnss_resets == 1
    assert c.gnss_position_gated == params.gnss_reset_after_rejections
    final_err = run.position_error_m()[-1] - offset
    assert np.linalg.norm(final_err[:2]) < 2.0


def test_imu_gap_is_bridged(sim, short_flight, clean_short):
    """0.3 s without IMU samples: sub-stepped prediction, no harm beyond a few dm."""
    truth, sensors, params = short_flight

    def tamper(i, s: NavSamples) -> NavSamples:
        if 1000 <= i < 1015:
            s = s._replace(imu=[])
        return s

    run = sim.run_filter(truth, sensors, params, tamper=tamper)
    assert run.final_state.counters.imu_used == clean_short.final_state.counters.imu_used - 30
    err_h = np.linalg.norm(run.position_error_m()[:, :2], axis=1)
    assert np.max(err_h[run.window(20.0)]) < 2.0
    assert np.all(np.isfinite(run.covariance))


def test_disturbed_magnetometer_rejected(sim, short_flight):
    """|B| twice the reference (a magnet nearby): not fused, counted invalid."""
    truth, sensors, params = short_flight

    def tamper(i, s: NavSamples) -> NavSamples:
        if 1000 <= i < 1100:
            s = s._replace(mag=[replace(m, field_frd_t=2.0 * m.field_frd_t) for m in s.mag])
        return s

    run = sim.run_filter(truth, sensors, params, tamper=tamper)
    assert run.final_state.counters.mag_invalid == 100
    assert math.degrees(sim.rms(run.heading_error_rad()[run.window(20.0)])) < 3.0


def test_duplicate_and_old_imu_samples_ignored(sim, short_flight):
    truth, sensors, params = short_flight

    def tamper(i, s: NavSamples) -> NavSamples:
        if i == 1000 and s.imu:
            s = s._replace(imu=list(s.imu) + [s.imu[-1]])          # duplicate time stamp
        return s

    run = sim.run_filter(truth, sensors, params, tamper=tamper)
    assert run.final_state.counters.imu_invalid == 1
    assert np.all(np.isfinite(run.position_ned_m))
