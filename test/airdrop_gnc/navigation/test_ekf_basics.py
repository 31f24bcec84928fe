"""Parameters, initialisation, strapdown exactness, purity and reproducibility."""

import math
from dataclasses import replace

import numpy as np
import pytest

from airdrop_gnc.navigation import (
    NavEstimate, NavInitialCondition, NavParams, NavSamples, nav_estimate, nav_init, nav_step)
from airdrop_gnc.navigation.rotations import (
    dcm_frd_to_ned, euler_321_from_quat, quat_from_euler_321, quat_from_rotvec, quat_multiply,
    yaw_from_quat_rad)
from airdrop_sim.environment import isa
from airdrop_sim.params_io import ParameterError, from_mapping, to_mapping


# ------------------------------------------------------------------ parameters

def test_params_defaults_and_round_trip():
    p = from_mapping(NavParams, {})
    assert p == NavParams()
    assert from_mapping(NavParams, to_mapping(p)) == p
    assert p.earth_field_ned_t == (2.0e-5, 0.0, 4.5e-5)


@pytest.mark.parametrize('mapping, field_name', [
    ({'gyro_noise_radps_rthz': -1.0}, 'gyro_noise_radps_rthz'),
    ({'gate_probability': 1.0}, 'gate_probability'),
    ({'gnss_latency_handling': 'guess'}, 'gnss_latency_handling'),
    ({'earth_field_ned_t': [1e-5, 0.0]}, 'earth_field_ned_t'),
    ({'history_s': math.nan}, 'history_s'),
    ({'no_such_field': 1.0}, 'no_such_field'),
])
def test_bad_params_name_the_field(mapping, field_name):
    with pytest.raises(ParameterError) as err:
        from_mapping(NavParams, mapping)
    assert err.value.field_path.startswith(field_name)


def test_direct_construction_is_validated_too():
    with pytest.raises(ParameterError):
        NavParams(baro_sigma_m=0.0)
    with pytest.raises(ValueError, match='horizontal field'):
        NavParams(earth_field_ned_t=(0.0, 0.0, 5e-5))


# ---------------------------------------------------------------- rotations

def test_rotation_helpers_agree():
    rng = np.random.default_rng(0)
    for _ in range(20):
        roll, pitch, yaw = rng.uniform(-1.2, 1.2, 3)
        q = quat_from_euler_321(roll, pitch, yaw)
        R = dcm_frd_to_ned(q)
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        np.testing.assert_allclose(euler_321_from_quat(q), (roll, pitch, yaw), atol=1e-12)
        assert yaw_from_quat_rad(q) == pytest.approx(yaw, abs=1e-12)
        phi = rng.normal(size=3) * 0.5
        R2 = dcm_frd_to_ned(quat_multiply(q, quat_from_rotvec(phi)))
        # Rotating by a body rotation vector: R2 = R Exp(phi).
        angle = np.linalg.norm(phi)
        k = phi / angle
        K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
        expm = np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K
        np.testing.assert_allclose(R2, R @ expm, atol=1e-12)


# ------------------------------------------------------------ initialisation

def test_init_from_first_fix_and_magnetometer(sim):
    yaw = math.radians(40.0)
    q = quat_from_euler_321(0.0, 0.0, yaw)
    b = dcm_frd_to_ned(q).T @ sim.EARTH_FIELD_NED_T
    fix = sim.Gnss(2.0, np.array([10.0, -5.0, -800.0]), np.array([12.0, 9.0, 4.0]),
                   (1.5, 3.0), 0.1)
    params = NavParams()
    state = nav_init(params, gnss=fix, mag=sim.Mag(2.0, b))
    est = nav_estimate(state, params)
    assert isinstance(est, NavEstimate)
    assert est.t_s == 2.0
    np.testing.assert_array_equal(est.position_ned_m, fix.position_ned_m)
    np.testing.assert_array_equal(est.velocity_ned_mps, fix.velocity_ned_mps)
    assert est.heading_rad == pytest.approx(yaw, abs=1e-9)
    roll, pitch, _ = euler_321_from_quat(est.quat_frd_to_ned)
    assert roll == pytest.approx(0.0, abs=1e-12) and pitch == pytest.approx(0.0, abs=1e-12)
    sig = np.sqrt(np.diag(est.covariance))
    np.testing.assert_allclose(sig[0:3], [1.5, 1.5, 3.0])
    np.testing.assert_allclose(sig[6:9], [params.init_tilt_sigma_rad] * 2
                               + [params.init_heading_sigma_rad])
    assert est.covariance.shape == (9, 9) and est.valid


def test_init_needs_a_valid_fix(sim):
    bad = sim.Gnss(0.0, np.full(3, np.nan), np.zeros(3), (1.5, 3.0), 0.1)
    with pytest.raises(ValueError):
        nav_init(NavParams(), gnss=bad)
    with pytest.raises(ValueError):
        nav_init(NavParams(), gnss=replace(bad, position_ned_m=np.zeros(3), fix=False))
    with pytest.raises(ValueError):
        nav_init(NavParams())


@pytest.fixture(scope='module')
def noise_free(sim):
    """Swinging, turning flight; (almost) perfect sensors; truth initial state."""
    truth = sim.make_truth(sim.FlightSpec(duration_s=40.0, swing_pitch_amp_rad=10 * sim.DEG,
                                          turns=((10.0, 70.0, sim.TURN_RATE_RADPS),)))
    spec = sim.SensorSpec(gyro_noise_radps_rthz=1e-6, accel_noise_mps2_rthz=1e-6,
                          gnss_position_sigma_m=(0.01, 0.01), gnss_velocity_sigma_mps=0.001,
                          baro_sigma_m=0.01, baro_drift_mps=0.0, mag_noise_fraction=1e-4)
    params = sim.nav_params_for(spec, gnss_position_sigma_floor_m=0.01,
                                gnss_velocity_sigma_floor_mps=0.001)
    initial = NavInitialCondition(t_s=0.0, position_ned_m=truth.position_ned_m[0],
                                  velocity_ned_mps=truth.velocity_ned_mps[0],
                                  quat_frd_to_ned=truth.quat[0], baro_bias_m=spec.baro_bias0_m,
                                  position_sigma_m=0.01, velocity_sigma_mps=0.001,
                                  attitude_sigma_rad=1e-3, gyro_bias_sigma_radps=1e-4,
                                  accel_bias_sigma_mps2=1e-3)
    return truth, sim.make_sensors(truth, spec), params, initial


def test_strapdown_matches_the_analytic_truth(sim, noise_free):
    """Pure dead reckoning (GNSS, baro, magnetometer withheld) from the truth state:
    the trapezoidal strapdown at 100 Hz follows the analytic trajectory, turn and
    0.3 Hz swing included, to centimetres over 20 s."""
    truth, sensors, params, initial = noise_free
    coast = replace(sensors, gnss=[], gnss_delivery_s=np.zeros(0), baro=[], mag=[])
    run = sim.run_filter(truth, coast, params, initial=initial, duration_s=20.0)
    assert np.max(np.linalg.norm(run.position_error_m(), axis=1)) < 0.05
    assert np.max(np.linalg.norm(run.velocity_error_mps(), axis=1)) < 0.01
    assert np.max(np.abs(np.degrees(run.attitude_error_ned_rad()))) < 0.01


def test_noise_free_fusion_is_exact(sim, noise_free):
    run = sim.run_filter(*noise_free[:3], initial=noise_free[3])
    assert np.max(np.linalg.norm(run.position_error_m(), axis=1)) < 0.02
    assert np.max(np.linalg.norm(run.velocity_error_mps(), axis=1)) < 0.005
    assert np.max(np.abs(np.degrees(run.heading_error_rad()))) < 0.2
    c = run.final_state.counters
    assert c.gnss_position_gated == 0 and c.baro_gated == 0 and c.mag_gated == 0


# -------------------------------------------------------- purity, determinism

@pytest.fixture(scope='module')
def short_inputs(sim):
    truth = sim.make_truth(sim.FlightSpec(duration_s=12.0, swing_pitch_amp_rad=10 * sim.DEG,
                                          turns=((4.0, 70.0, sim.TURN_RATE_RADPS),)))
    spec = replace(sim.MAIN_SENSORS, seed=21)
    return truth, spec


def test_reproducible(sim, short_inputs):
    truth, spec = short_inputs
    params = sim.nav_params_for(spec)
    a = sim.run_filter(truth, sim.make_sensors(truth, spec), params)
    b = sim.run_filter(truth, sim.make_sensors(truth, spec), params)
    for name in ('t_s', 'position_ned_m', 'velocity_ned_mps', 'quat', 'covariance'):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert a.final_state.counters == b.final_state.counters
    other = sim.run_filter(truth, sim.make_sensors(truth, replace(spec, seed=22)), params)
    assert not np.array_equal(a.position_ned_m, other.position_ned_m)


def test_nav_step_is_pure(sim, short_inputs):
    truth, spec = short_inputs
    sensors = sim.make_sensors(truth, spec)
    params = sim.nav_params_for(spec)
    state = nav_init(params, gnss=sensors.gnss[0], mag=sensors.mag[0])
    samples = NavSamples(imu=sensors.imu[1:51], gnss=sensors.gnss[1:3],
                         baro=sensors.baro[1:13], mag=sensors.mag[1:26])
    x_before = state.current.x.copy()
    P_before = state.current.P.copy()
    s1, e1 = nav_step(state, samples, params)
    s2, e2 = nav_step(state, samples, params)
    np.testing.assert_array_equal(state.current.x, x_before)
    np.testing.assert_array_equal(state.current.P, P_before)
    np.testing.assert_array_equal(s1.current.x, s2.current.x)
    np.testing.assert_array_equal(e1.covariance, e2.covariance)
    # Order inside a list does not matter; a plain 4-tuple works too.
    s3, e3 = nav_step(state, (samples.imu[::-1], samples.gnss[::-1], samples.baro[::-1],
                              samples.mag[::-1]), params)
    np.testing.assert_array_equal(e3.position_ned_m, e1.position_ned_m)
    # Nothing new: same estimate.
    s4, e4 = nav_step(s1, NavSamples(), params)
    np.testing.assert_array_equal(e4.position_ned_m, e1.position_ned_m)
    assert e4.t_s == e1.t_s == pytest.approx(0.5)


def test_velocity_sigma_forms_and_unusable_fixes(sim, short_inputs):
    truth, spec = short_inputs
    sensors = sim.make_sensors(truth, spec)
    params = sim.nav_params_for(spec)
    state = nav_init(params, gnss=sensors.gnss[0], mag=sensors.mag[0])
    g = sensors.gnss[1]
    forms = [replace(g, velocity_sigma_mps=0.1), replace(g, velocity_sigma_mps=(0.1, 0.2)),
             replace(g, velocity_sigma_mps=np.array([0.1, 0.1, 0.2]))]
    unusable = [replace(g, position_sigma_m=(math.inf, math.inf)),
                replace(g, velocity_sigma_mps=(0.1, 0.2, 0.3, 0.4)),
                replace(g, velocity_ned_mps=np.zeros(2))]
    for fix in forms:
        s, _ = nav_step(state, NavSamples(imu=sensors.imu[1:21], gnss=[fix]), params)
        assert s.counters.gnss_position_fused == 1 and s.counters.gnss_invalid == 0
    s, _ = nav_step(state, NavSamples(imu=sensors.imu[1:21], gnss=unusable), params)
    assert s.counters.gnss_invalid == 3 and s.counters.gnss_position_fused == 0


def test_old_samples_are_stale_or_extrapolated(sim, short_inputs):
    truth, spec = short_inputs
    sensors = sim.make_sensors(truth, spec)
    params = sim.nav_params_for(spec, history_s=0.5, gnss_max_age_s=1.5)
    state = nav_init(params, gnss=sensors.gnss[0], mag=sensors.mag[0])
    state, _ = nav_step(state, NavSamples(imu=sensors.imu[1:301]), params)      # to 3 s
    old_fix = sensors.gnss[10]                    # epoch 2.0 s: 1 s old, beyond the history
    ancient_fix = sensors.gnss[5]                 # epoch 1.0 s: older than gnss_max_age_s
    old_baro = sensors.baro[50]                   # 2.0 s
    s, est = nav_step(state, NavSamples(gnss=[old_fix, ancient_fix], baro=[old_baro]), params)
    c = s.counters
    assert c.gnss_extrapolated == 1 and c.gnss_position_fused == 1
    assert c.gnss_stale == 1 and c.baro_stale == 1
    k = truth.index(est.t_s)
    assert np.linalg.norm(est.position_ned_m - truth.position_ned_m[k]) < 5.0
    # Samples before the start of the filter are ignored.
    s2, _ = nav_step(nav_init(params, gnss=sensors.gnss[5], mag=sensors.mag[25]),
                     NavSamples(imu=sensors.imu[50:150]), params)
    assert s2.counters.imu_stale == 51 and s2.counters.imu_used == 49     # 0.50-1.00 s: stale


def test_baro_outside_isa_range_is_invalid(sim, short_inputs):
    truth, spec = short_inputs
    sensors = sim.make_sensors(truth, spec)
    params = sim.nav_params_for(spec)
    state = nav_init(params, gnss=sensors.gnss[0], mag=sensors.mag[0])
    too_low = replace(sensors.baro[1], pressure_pa=isa(20000.0).pressure_pa * 0.5)
    s, _ = nav_step(state, NavSamples(imu=sensors.imu[1:5], baro=[too_low]), params)
    assert s.counters.baro_invalid == 1 and s.counters.baro_fused == 0
