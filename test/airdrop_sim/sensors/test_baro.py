"""Barometer model: ideal ISA pressure and its inversion, ground altitude, noise, bias and
drift, quantisation, rate and latency, an injected atmosphere, reproducibility."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from airdrop_sim.environment import Atmosphere, isa, pressure_altitude_m
from airdrop_sim.sensors import baro


def quiet(**overrides) -> baro.BaroParams:
    return dataclasses.replace(baro.BaroParams.ideal(), **overrides)


def pressures(out):
    return np.array([s.pressure_pa for _, s in out])


@pytest.mark.parametrize('ground_altitude_m', [0.0, 1340.0, -200.0])
@pytest.mark.parametrize('height_agl_m', [0.0, 2.5, 800.0, 4500.0])
def test_ideal_baro_gives_isa_pressure_and_inverts(truth_factory, ground_altitude_m,
                                                   height_agl_m):
    params = baro.BaroParams.ideal()
    state = baro.initial_state(params, np.random.default_rng(0))
    truth = truth_factory(position_ned_m=(12.0, -7.0, -height_agl_m))
    _, (s,) = baro.step(state, truth, params, np.random.default_rng(1),
                        ground_altitude_m=ground_altitude_m)
    air = isa(ground_altitude_m + height_agl_m)
    assert s.pressure_pa == air.pressure_pa
    assert s.temperature_k == air.temperature_k
    assert pressure_altitude_m(s.pressure_pa) - ground_altitude_m == pytest.approx(
        height_agl_m, abs=1e-6)


def test_ground_altitude_is_required(truth_factory):
    params = baro.BaroParams()
    state = baro.initial_state(params, np.random.default_rng(0))
    with pytest.raises(TypeError):
        baro.step(state, truth_factory(), params, np.random.default_rng(1))


def test_injected_atmosphere_is_used(truth_factory):
    def hot_day(altitude_m):
        a = isa(altitude_m)
        return Atmosphere(a.density_kgpm3, a.pressure_pa + 500.0, a.temperature_k + 15.0,
                          a.speed_of_sound_mps)

    params = baro.BaroParams.ideal()
    state = baro.initial_state(params, np.random.default_rng(0))
    _, (s,) = baro.step(state, truth_factory(position_ned_m=(0, 0, -100.0)), params,
                        np.random.default_rng(1), ground_altitude_m=0.0, atmosphere=hot_day)
    assert s.pressure_pa == isa(100.0).pressure_pa + 500.0
    assert s.temperature_k == isa(100.0).temperature_k + 15.0


def test_pressure_and_temperature_noise_sigma(runner):
    params = quiet(pressure_noise_sigma_pa=4.0, temperature_noise_sigma_k=0.1)
    state = baro.initial_state(params, np.random.default_rng(2))
    _, out = runner(baro.step, state, params, np.random.default_rng(3), 20_000, 0.04,
                    ground_altitude_m=300.0)
    air = isa(1300.0)
    p = pressures(out)
    assert p.std() == pytest.approx(4.0, rel=0.05)
    assert abs(p.mean() - air.pressure_pa) < 4 * 4.0 / math.sqrt(20_000)
    assert np.std([s.temperature_k for _, s in out]) == pytest.approx(0.1, rel=0.05)


def test_fixed_and_turn_on_bias():
    params = quiet(bias_pa=-35.0, bias_initial_sigma_pa=20.0)
    biases = np.array([baro.initial_state(params, np.random.default_rng(seed)).bias_random_pa
                       for seed in range(800)])
    assert biases.std() == pytest.approx(20.0, rel=0.1)


def test_fixed_bias_offsets_the_pressure(truth_factory):
    params = quiet(bias_pa=-35.0)
    state = baro.initial_state(params, np.random.default_rng(0))
    _, (s,) = baro.step(state, truth_factory(), params, np.random.default_rng(1),
                        ground_altitude_m=0.0)
    assert s.pressure_pa == pytest.approx(isa(1000.0).pressure_pa - 35.0, abs=1e-9)


def test_bias_drift_grows_like_root_t(runner):
    k = 0.3
    params = quiet(rate_hz=5.0, bias_drift_pa_per_rts=k)
    state = baro.initial_state(params, np.random.default_rng(4))
    _, out = runner(baro.step, state, params, np.random.default_rng(5), 50_000, 0.2,
                    ground_altitude_m=0.0)
    b = pressures(out) - isa(1000.0).pressure_pa
    spread = {}
    for lag_s in (1.0, 100.0):
        lag = int(lag_s * 5)
        spread[lag_s] = (b[lag:] - b[:-lag]).std()
        assert spread[lag_s] == pytest.approx(k * math.sqrt(lag_s), rel=0.3)
    assert 7.0 < spread[100.0] / spread[1.0] < 14.0


def test_quantisation(runner):
    params = baro.BaroParams(quantisation_pa=2.0)
    state = baro.initial_state(params, np.random.default_rng(0))
    _, out = runner(baro.step, state, params, np.random.default_rng(1), 400, 0.04,
                    ground_altitude_m=0.0)
    p = pressures(out)
    assert np.array_equal(p / 2.0, np.round(p / 2.0))
    assert len(np.unique(p)) > 3


@pytest.mark.parametrize('accumulate', [False, True])
def test_250_samples_in_10_s_with_20_ms_latency(runner, accumulate):
    params = baro.BaroParams()
    assert params.latency_s == 0.02
    state = baro.initial_state(params, np.random.default_rng(0))
    _, out = runner(baro.step, state, params, np.random.default_rng(1), 1000, 0.01,
                    accumulate=accumulate, ground_altitude_m=0.0)
    assert len(out) == 250
    assert all(t == pytest.approx(s.t_s + 0.02, abs=1e-9) for t, s in out)


def test_dropouts_thin_the_stream(runner):
    p = 0.25
    params = baro.BaroParams(dropout_probability=p)
    state = baro.initial_state(params, np.random.default_rng(0))
    n = 5000
    _, out = runner(baro.step, state, params, np.random.default_rng(1), n, 0.04,
                    ground_altitude_m=0.0)
    assert abs(len(out) - (1 - p) * n) < 4.5 * math.sqrt(n * p * (1 - p))


def test_same_seed_same_stream_different_seed_different(runner):
    def stream(seed):
        rng = np.random.default_rng(seed)
        params = baro.BaroParams()
        state = baro.initial_state(params, rng)
        _, out = runner(baro.step, state, params, rng, 200, 0.01, ground_altitude_m=50.0)
        return [(s.t_s, s.pressure_pa, s.temperature_k) for _, s in out]

    assert stream(5) == stream(5)
    assert stream(5) != stream(6)
