"""GNSS model: ideal output, latency and epoch, white and Gauss-Markov error statistics,
outage window, dropouts, reported sigmas, reproducibility."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from airdrop_sim.sensors import gnss


def quiet(**overrides) -> gnss.GnssParams:
    return dataclasses.replace(gnss.GnssParams.ideal(), **overrides)


def positions(out):
    return np.array([s.position_ned_m for _, s in out])


def velocities(out):
    return np.array([s.velocity_ned_mps for _, s in out])


def autocorrelation(x: np.ndarray, lag: int) -> float:
    x = x - x.mean()
    return float(np.dot(x[:-lag], x[lag:]) / np.dot(x, x))


def test_ideal_gnss_reproduces_position_and_velocity(truth_factory, runner):
    def truth_at(t):
        return truth_factory(t, position_ned_m=(100.0 + 3.0 * t, -50.0 + t * t, -900.0 + 5.0 * t),
                             velocity_ned_mps=(3.0, 2.0 * t, 5.0))

    params = gnss.GnssParams.ideal()
    state = gnss.initial_state(params, np.random.default_rng(0))
    _, out = runner(gnss.step, state, params, np.random.default_rng(1), 500, 0.01,
                    truth_at=truth_at)
    assert len(out) == 25
    for t, s in out:
        tr = truth_at(t)
        assert s.fix and s.t_s == t
        assert np.array_equal(s.position_ned_m, tr.position_ned_m)
        assert np.array_equal(s.velocity_ned_mps, tr.velocity_ned_mps)
        assert s.position_sigma_m == (0.0, 0.0)


@pytest.mark.parametrize('latency_s, delay_s', [(0.0, 0.0), (0.1, 0.1), (0.105, 0.11),
                                                (0.25, 0.25)])
def test_sample_arrives_at_first_step_after_epoch_plus_latency(runner, latency_s, delay_s):
    params = gnss.GnssParams(latency_s=latency_s)
    state = gnss.initial_state(params, np.random.default_rng(0))
    _, out = runner(gnss.step, state, params, np.random.default_rng(1), 1000, 0.01)
    epochs = [s.t_s for _, s in out]
    assert epochs == pytest.approx([0.2 * k for k in range(len(out))], abs=1e-9)
    # Epochs 0, 0.2, ..., 9.8; the loop's last step is 9.99.
    assert len(out) == sum(1 for k in range(50) if 0.2 * k + delay_s <= 9.99 + 1e-9)
    assert len(out) == (49 if delay_s > 0.19 else 50)
    for t, s in out:
        assert t == pytest.approx(s.t_s + delay_s, abs=1e-9)


def test_latency_tolerates_an_accumulating_loop_clock(runner):
    params = gnss.GnssParams(latency_s=0.1)
    state = gnss.initial_state(params, np.random.default_rng(0))
    _, out = runner(gnss.step, state, params, np.random.default_rng(1), 1000, 0.01,
                    accumulate=True)
    assert len(out) == 50
    assert all(t == pytest.approx(s.t_s + 0.1, abs=1e-9) for t, s in out)


def test_white_position_and_velocity_sigma(runner):
    params = quiet(horizontal_position_white_sigma_m=0.3, vertical_position_white_sigma_m=0.5,
                   horizontal_velocity_sigma_mps=0.05, vertical_velocity_sigma_mps=0.1)
    state = gnss.initial_state(params, np.random.default_rng(2))
    truth_pos = np.array([0.0, 0.0, -1000.0])
    _, out = runner(gnss.step, state, params, np.random.default_rng(3), 15_000, 0.2)
    sp = (positions(out) - truth_pos).std(axis=0)
    sv = velocities(out).std(axis=0)
    assert np.allclose(sp, [0.3, 0.3, 0.5], rtol=0.05), sp
    assert np.allclose(sv, [0.05, 0.05, 0.1], rtol=0.05), sv
    # Uncorrelated from one epoch to the next.
    assert abs(autocorrelation(positions(out)[:, 0], 1)) < 0.05


def test_gauss_markov_sigma_and_time_constant(runner):
    tau_s, dt_s = 20.0, 0.2
    params = quiet(horizontal_position_correlated_sigma_m=1.5,
                   vertical_position_correlated_sigma_m=3.0, position_correlation_time_s=tau_s)
    state = gnss.initial_state(params, np.random.default_rng(4))
    _, out = runner(gnss.step, state, params, np.random.default_rng(5), 100_000, dt_s)
    err = positions(out) - np.array([0.0, 0.0, -1000.0])
    assert np.allclose(err.std(axis=0), [1.5, 1.5, 3.0], rtol=0.1), err.std(axis=0)
    lag = int(tau_s / dt_s)
    rho = np.array([[autocorrelation(err[:, i], m * lag) for i in range(3)] for m in (1, 3)])
    assert np.allclose(rho[0], math.exp(-1.0), atol=0.08), rho
    assert np.all(rho[1] < 0.15), rho
    # Time constant from the lag-tau correlation, pooled over the axes.
    assert -tau_s / math.log(rho[0].mean()) == pytest.approx(tau_s, rel=0.2)


def test_default_correlation_time_is_100_s_and_error_is_smooth(runner):
    params = gnss.GnssParams()
    assert params.position_correlation_time_s == 100.0
    params = dataclasses.replace(params, horizontal_position_white_sigma_m=0.0,
                                 vertical_position_white_sigma_m=0.0)
    state = gnss.initial_state(params, np.random.default_rng(6))
    _, out = runner(gnss.step, state, params, np.random.default_rng(7), 500, 0.2)
    step_m = np.diff(positions(out), axis=0)
    # One 0.2 s step of a 100 s, 1.5 m process moves sigma sqrt(1 - phi^2) ~ 0.095 m.
    expected = 1.5 * math.sqrt(1.0 - math.exp(-0.4 / 100.0))
    assert step_m[:, :2].std() == pytest.approx(expected, rel=0.15)


def test_outage_window_reports_no_fix(runner):
    params = gnss.GnssParams(outage_start_s=2.0, outage_duration_s=2.0, latency_s=0.0)
    state = gnss.initial_state(params, np.random.default_rng(0))
    _, out = runner(gnss.step, state, params, np.random.default_rng(1), 1000, 0.01)
    assert len(out) == 50
    lost = [s for _, s in out if not s.fix]
    assert [s.t_s for s in lost] == pytest.approx([2.0 + 0.2 * k for k in range(10)])
    for s in lost:
        assert np.all(np.isnan(s.position_ned_m)) and np.all(np.isnan(s.velocity_ned_mps))
        assert s.position_sigma_m == (math.inf, math.inf)
    for _, s in out:
        if s.fix:
            assert np.all(np.isfinite(s.position_ned_m))
            assert not 2.0 <= s.t_s < 4.0


def test_no_outage_by_default(runner):
    params = gnss.GnssParams()
    state = gnss.initial_state(params, np.random.default_rng(0))
    _, out = runner(gnss.step, state, params, np.random.default_rng(1), 1000, 0.01)
    assert all(s.fix for _, s in out)


def test_dropouts_thin_the_stream(runner):
    p = 0.3
    params = gnss.GnssParams(dropout_probability=p)
    state = gnss.initial_state(params, np.random.default_rng(0))
    n = 5000
    _, out = runner(gnss.step, state, params, np.random.default_rng(1), n, 0.2)
    assert abs(len(out) - (1 - p) * n) < 4.5 * math.sqrt(n * p * (1 - p))


def test_reported_sigmas(truth_factory):
    params = gnss.GnssParams(latency_s=0.0)
    state = gnss.initial_state(params, np.random.default_rng(0))
    _, (s,) = gnss.step(state, truth_factory(), params, np.random.default_rng(0))
    assert s.position_sigma_m == pytest.approx((math.hypot(1.5, 0.3), math.hypot(3.0, 0.5)))
    assert s.velocity_sigma_mps == (0.05, 0.1)


def test_same_seed_same_stream_different_seed_different(runner):
    def stream(seed):
        rng = np.random.default_rng(seed)
        params = gnss.GnssParams()
        state = gnss.initial_state(params, rng)
        _, out = runner(gnss.step, state, params, rng, 500, 0.01)
        return [(s.t_s, *s.position_ned_m, *s.velocity_ned_mps) for _, s in out]

    assert stream(3) == stream(3)
    assert stream(3) != stream(4)
