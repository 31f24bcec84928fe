"""Magnetometer model: ideal R^T B_ned (against scipy's rotation), noise, hard iron,
quantisation, saturation, rate, reproducibility."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from airdrop_sim.model.rotations import quat_from_euler
from airdrop_sim.sensors import magnetometer as mag

B_NED = np.array([2.0e-5, 0.0, 4.5e-5])


def quiet(**overrides) -> mag.MagnetometerParams:
    return dataclasses.replace(mag.MagnetometerParams.ideal(), **overrides)


def fields(out):
    return np.array([s.field_frd_t for _, s in out])


def test_default_earth_field_is_mid_latitude():
    params = mag.MagnetometerParams()
    b = np.array(params.earth_field_ned_t)
    assert np.array_equal(b, B_NED)
    assert np.linalg.norm(b) == pytest.approx(49.2e-6, rel=0.01)
    assert math.degrees(math.atan2(b[2], math.hypot(b[0], b[1]))) == pytest.approx(66.0, abs=0.5)


@pytest.mark.parametrize('euler, expected', [
    ((0.0, 0.0, 0.0), (2.0e-5, 0.0, 4.5e-5)),
    ((0.0, 0.0, math.pi / 2), (0.0, -2.0e-5, 4.5e-5)),     # nose east: north is to the left
    ((0.0, 0.0, math.pi), (-2.0e-5, 0.0, 4.5e-5)),
    ((math.pi, 0.0, 0.0), (2.0e-5, 0.0, -4.5e-5)),          # inverted
])
def test_ideal_field_at_known_attitudes(truth_factory, euler, expected):
    params = mag.MagnetometerParams.ideal()
    state = mag.initial_state(params, np.random.default_rng(0))
    _, (s,) = mag.step(state, truth_factory(quat_frd_to_ned=quat_from_euler(*euler)), params,
                       np.random.default_rng(1))
    assert np.allclose(s.field_frd_t, expected, atol=1e-18)


def test_ideal_field_is_rotation_transpose_times_b_ned(truth_factory, runner):
    attitude_rng = np.random.default_rng(9)
    quats = {}

    def truth_at(t):
        q = quat_from_euler(*attitude_rng.uniform(-3.0, 3.0, 3))
        quats[t] = q
        return truth_factory(t, quat_frd_to_ned=q)

    params = mag.MagnetometerParams.ideal()
    state = mag.initial_state(params, np.random.default_rng(0))
    _, out = runner(mag.step, state, params, np.random.default_rng(1), 100, 0.02,
                    truth_at=truth_at)
    assert len(out) == 100
    for t, s in out:
        w, x, y, z = quats[t]
        r = Rotation.from_quat([x, y, z, w]).as_matrix()       # independent of the kernel
        assert np.allclose(s.field_frd_t, r.T @ B_NED, rtol=0.0, atol=1e-18)


def test_noise_sigma_and_hard_iron(runner):
    hard = (1e-6, -2e-6, 5e-7)
    params = quiet(noise_sigma_t=3e-7, hard_iron_bias_frd_t=hard)
    state = mag.initial_state(params, np.random.default_rng(2))
    _, out = runner(mag.step, state, params, np.random.default_rng(3), 20_000, 0.02)
    f = fields(out)
    assert np.allclose(f.std(axis=0), 3e-7, rtol=0.05)
    assert np.allclose(f.mean(axis=0), B_NED + np.array(hard), rtol=0.0,
                       atol=4 * 3e-7 / math.sqrt(20_000))


def test_random_hard_iron_residual():
    params = quiet(hard_iron_initial_sigma_t=5e-7)
    bias = np.array([mag.initial_state(params, np.random.default_rng(seed)).hard_iron_frd_t
                     for seed in range(400)])
    assert bias.std() == pytest.approx(5e-7, rel=0.1)


def test_quantisation_and_saturation(truth_factory):
    params = quiet(quantisation_t=1e-6, range_t=3e-5, earth_field_ned_t=(2.04e-5, -1.0e-4, 0.0))
    state = mag.initial_state(params, np.random.default_rng(0))
    _, (s,) = mag.step(state, truth_factory(), params, np.random.default_rng(1))
    assert np.allclose(s.field_frd_t, [2.0e-5, -3e-5, 0.0], rtol=0.0, atol=1e-20)
    assert s.field_frd_t[1] == -3e-5


def test_default_quantisation_is_the_lis3mdl_count(runner):
    params = mag.MagnetometerParams()
    assert params.quantisation_t == pytest.approx(1.4616e-8, rel=1e-4)
    state = mag.initial_state(params, np.random.default_rng(0))
    _, out = runner(mag.step, state, params, np.random.default_rng(1), 100, 0.02)
    counts = fields(out) / params.quantisation_t
    assert np.allclose(counts, np.round(counts), atol=1e-6)


@pytest.mark.parametrize('accumulate', [False, True])
def test_500_samples_in_10_s(runner, accumulate):
    params = mag.MagnetometerParams()
    state = mag.initial_state(params, np.random.default_rng(0))
    _, out = runner(mag.step, state, params, np.random.default_rng(1), 1000, 0.01,
                    accumulate=accumulate)
    assert len(out) == 500
    assert np.allclose(np.diff([s.t_s for _, s in out]), 0.02)


def test_same_seed_same_stream_different_seed_different(runner):
    def stream(seed):
        rng = np.random.default_rng(seed)
        params = mag.MagnetometerParams()
        state = mag.initial_state(params, rng)
        _, out = runner(mag.step, state, params, rng, 100, 0.01)
        return [(s.t_s, *s.field_frd_t) for _, s in out]

    assert stream(1) == stream(1)
    assert stream(1) != stream(2)
