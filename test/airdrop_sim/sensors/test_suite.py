"""Sensor suite: rates of all four sensors, dropouts, one seed -> four streams,
reproducibility, no hidden state, equivalence with the sensors stepped alone."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from airdrop_sim.environment import isa
from airdrop_sim.sensors import (
    SENSOR_KINDS, SensorSuite, SensorSuiteParams, baro, gnss, imu, initial_suite_state,
    magnetometer, sensor_generators, step_suite)

GROUND_M = 1200.0


def flight_truth(truth_factory, t):
    """A gently turning, descending payload (so every channel changes)."""
    return truth_factory(t, position_ned_m=(4.0 * t, 1.0 * t, -800.0 + 4.5 * t),
                         velocity_ned_mps=(4.0, 1.0, 4.5),
                         quat_frd_to_ned=(math.cos(0.05 * t), 0.0, 0.0, math.sin(0.05 * t)),
                         rates_frd_radps=(0.0, 0.0, 0.1))


def run_suite(suite, seed, n_steps, dt_s, truth_factory, accumulate=False):
    state = suite.initial_state(seed)
    streams = {kind: [] for kind in SENSOR_KINDS}
    t = 0.0
    for k in range(n_steps):
        if not accumulate:
            t = k * dt_s
        state, readings = suite.step(state, flight_truth(truth_factory, t))
        for kind in SENSOR_KINDS:
            streams[kind].extend((t, s) for s in getattr(readings, kind))
        if accumulate:
            t += dt_s
    return state, streams


def flatten(streams):
    out = {}
    for kind, items in streams.items():
        rows = []
        for t, s in items:
            row = [t]
            for f in dataclasses.fields(s):
                v = getattr(s, f.name)
                row.extend(np.ravel(v).tolist() if isinstance(v, (np.ndarray, tuple)) else [v])
            rows.append(tuple(row))
        out[kind] = rows
    return out


@pytest.mark.parametrize('accumulate', [False, True])
def test_counts_over_10_s_at_10_ms(truth_factory, accumulate):
    suite = SensorSuite(ground_altitude_m=GROUND_M)
    _, streams = run_suite(suite, 1, 1000, 0.01, truth_factory, accumulate)
    assert {k: len(v) for k, v in streams.items()} == {
        'imu': 1000, 'gnss': 50, 'baro': 250, 'magnetometer': 500}


def test_dropouts_scale_every_count(truth_factory):
    p = 0.25
    params = SensorSuiteParams(
        imu=imu.ImuParams(dropout_probability=p), gnss=gnss.GnssParams(dropout_probability=p),
        baro=baro.BaroParams(dropout_probability=p),
        magnetometer=magnetometer.MagnetometerParams(dropout_probability=p))
    suite = SensorSuite(ground_altitude_m=GROUND_M, params=params)
    _, streams = run_suite(suite, 2, 6000, 0.01, truth_factory)
    for kind, n in (('imu', 6000), ('gnss', 300), ('baro', 1500), ('magnetometer', 3000)):
        count = len(streams[kind])
        assert abs(count - (1 - p) * n) < 4.5 * math.sqrt(n * p * (1 - p)), (kind, count)


def test_ideal_suite_reads_the_truth(truth_factory):
    suite = SensorSuite(ground_altitude_m=GROUND_M, params=SensorSuiteParams.ideal())
    _, streams = run_suite(suite, 0, 100, 0.01, truth_factory)
    for t, s in streams['gnss']:
        assert np.array_equal(s.position_ned_m, flight_truth(truth_factory, t).position_ned_m)
    for t, s in streams['imu']:
        assert np.array_equal(s.angular_velocity_frd_radps, [0.0, 0.0, 0.1])


def test_same_seed_identical_different_seed_different(truth_factory):
    suite = SensorSuite(ground_altitude_m=GROUND_M)
    a = flatten(run_suite(suite, 42, 300, 0.01, truth_factory)[1])
    b = flatten(run_suite(suite, 42, 300, 0.01, truth_factory)[1])
    c = flatten(run_suite(suite, 43, 300, 0.01, truth_factory)[1])
    assert a == b
    for kind in SENSOR_KINDS:
        assert a[kind] != c[kind], kind
        assert [r[0] for r in a[kind]] == [r[0] for r in c[kind]]   # same times, other noise


def test_stepping_a_state_twice_gives_the_same_readings(truth_factory):
    suite = SensorSuite(ground_altitude_m=GROUND_M)
    state = suite.initial_state(7)
    for k in range(37):                               # somewhere mid-stream
        state, _ = suite.step(state, flight_truth(truth_factory, 0.01 * k))
    snapshot = state.rng_states
    truth = flight_truth(truth_factory, 0.37)
    first_state, first = suite.step(state, truth)
    second_state, second = suite.step(state, truth)
    assert flatten({'x': [(0, s) for s in first.imu + first.magnetometer]}) == \
        flatten({'x': [(0, s) for s in second.imu + second.magnetometer]})
    assert len(first) == len(second) > 0
    assert state.rng_states is snapshot
    assert first_state.rng_states[0] == second_state.rng_states[0]
    assert first_state.rng_states[0] != state.rng_states[0]


def test_suite_equals_the_sensors_stepped_alone_with_spawned_generators(truth_factory):
    seed, params = 5, SensorSuiteParams()
    g_imu, g_gnss, g_baro, g_mag = sensor_generators(seed)
    # The documented spawning: SeedSequence(seed).spawn(4) -> PCG64 each.
    children = np.random.SeedSequence(seed).spawn(4)
    assert g_imu.random() == np.random.Generator(np.random.PCG64(children[0])).random()
    g_imu, g_gnss, g_baro, g_mag = sensor_generators(seed)

    states = [imu.initial_state(params.imu, g_imu), gnss.initial_state(params.gnss, g_gnss),
              baro.initial_state(params.baro, g_baro),
              magnetometer.initial_state(params.magnetometer, g_mag)]
    alone = {kind: [] for kind in SENSOR_KINDS}
    suite_state = initial_suite_state(params, seed)
    together = {kind: [] for kind in SENSOR_KINDS}
    for k in range(200):
        t = 0.01 * k
        truth = flight_truth(truth_factory, t)
        states[0], out = imu.step(states[0], truth, params.imu, g_imu)
        alone['imu'] += [(t, s) for s in out]
        states[1], out = gnss.step(states[1], truth, params.gnss, g_gnss)
        alone['gnss'] += [(t, s) for s in out]
        states[2], out = baro.step(states[2], truth, params.baro, g_baro,
                                   ground_altitude_m=GROUND_M)
        alone['baro'] += [(t, s) for s in out]
        states[3], out = magnetometer.step(states[3], truth, params.magnetometer, g_mag)
        alone['magnetometer'] += [(t, s) for s in out]
        suite_state, readings = step_suite(suite_state, truth, params,
                                           ground_altitude_m=GROUND_M)
        for kind in SENSOR_KINDS:
            together[kind] += [(t, s) for s in getattr(readings, kind)]
    assert flatten(alone) == flatten(together)


def test_changing_one_sensor_leaves_the_others_streams_alone(truth_factory):
    base = SensorSuite(ground_altitude_m=GROUND_M)
    other = SensorSuite(ground_altitude_m=GROUND_M, params=dataclasses.replace(
        base.params, gnss=gnss.GnssParams(horizontal_position_white_sigma_m=2.0)))
    a = flatten(run_suite(base, 9, 100, 0.01, truth_factory)[1])
    b = flatten(run_suite(other, 9, 100, 0.01, truth_factory)[1])
    assert a['imu'] == b['imu'] and a['baro'] == b['baro']
    assert a['magnetometer'] == b['magnetometer'] and a['gnss'] != b['gnss']


@pytest.mark.parametrize('seed', [-1, 1.5, True, 'x'])
def test_bad_seed_is_refused(seed):
    with pytest.raises(ValueError, match='seed'):
        sensor_generators(seed)


def test_ground_altitude_reaches_the_barometer(truth_factory):
    params = SensorSuiteParams.ideal()
    readings = []
    for ground in (0.0, 1500.0):
        suite = SensorSuite(ground_altitude_m=ground, params=params)
        _, r = suite.step(suite.initial_state(0), flight_truth(truth_factory, 0.0))
        readings.append(r.baro[0].pressure_pa)
    assert readings == [isa(800.0).pressure_pa, isa(2300.0).pressure_pa]
