"""Wind / airspeed estimation: the Kalman filter and the circle fit.

The filter is fed at 50 Hz from the synthetic truth (heading with 1 deg noise, ground
velocity with 0.1 m/s noise).  Tolerances (steady 5 m/s wind, 15 m/s airspeed): after the
first full turn the wind is within 1 m/s and ``converged``, airspeed within 0.5 m/s;
before any turn it is not ``converged``.  (The chain fed by the navigation filter is in
test_ekf_accuracy.)
"""

import math

import numpy as np
import pytest

from airdrop_gnc.navigation import (
    WindEstimate, WindInputs, WindParams, fit_wind_circle, wind_estimate_from_circle, wind_init,
    wind_step)
from airdrop_sim.params_io import ParameterError, from_mapping


def _drive(truth, params, *, seed=0, heading_noise_rad=math.radians(1.0),
           velocity_noise_mps=0.1, heading_sigma_rad=math.radians(1.0)):
    rng = np.random.default_rng(seed)
    state = wind_init(params, 0.0)
    out = []
    for k in range(0, len(truth.t_s), 2):                       # 50 Hz
        vg = truth.velocity_ned_mps[k, :2] + rng.normal(size=2) * velocity_noise_mps
        psi = truth.heading_rad[k] + rng.normal() * heading_noise_rad
        inputs = WindInputs(vg, psi, velocity_noise_mps, heading_sigma_rad)
        state, est = wind_step(state, inputs, params, truth.t_s[k] - state.t_s)
        out.append(est)
    return state, out


@pytest.fixture(scope='module')
def calm_wind(calm_truth):
    return _drive(calm_truth, WindParams())


def test_not_converged_before_the_turn(calm_wind):
    _, out = calm_wind
    before = [e for e in out if e.t_s < 30.0]
    assert before and not any(e.converged for e in before)
    # The along-track split is unobservable: its variance stays near the prior.
    assert np.sqrt(np.linalg.eigvalsh(before[-1].covariance)[-1]) > 3.0


def test_converged_after_the_first_full_turn(calm_wind, calm_truth):
    state, out = calm_wind
    wind_truth = np.array(calm_truth.spec.wind_ned_mps[:2])
    after = [e for e in out if e.t_s >= 93.0]                   # turn 30-93 s: 360 deg
    assert all(isinstance(e, WindEstimate) for e in after)
    assert all(e.converged for e in after)
    for e in after:
        assert np.linalg.norm(e.wind_ned_mps[:2] - wind_truth) < 1.0
        assert abs(e.airspeed_mps - calm_truth.spec.airspeed_mps) < 0.5
        assert e.wind_ned_mps[2] == 0.0
    final = after[-1]
    assert np.linalg.norm(final.wind_ned_mps[:2] - wind_truth) < 0.3
    assert abs(final.airspeed_mps - 15.0) < 0.2
    # Convergence needs half a turn: 30 s + 1.5 s + 180 deg / (6 deg/s) = 61.5 s
    # (a little earlier with 1 deg of heading noise widening the span).
    first = next(e.t_s for e in out if e.converged)
    assert 59.0 <= first < 93.0
    assert state.heading_span_rad == pytest.approx(2.0 * math.pi, abs=0.2)   # + noise extremes
    assert state.n_fused > 500 and state.n_gated == 0 and state.n_invalid == 0


def test_other_wind_and_the_filter_fails_without_heading_change(sim):
    """8 m/s from the south-west; and the same flight without a turn never converges."""
    spec = sim.FlightSpec(duration_s=100.0, wind_ned_mps=(5.657, 5.657, 0.0),
                          turns=((20.0, 80.0, -sim.TURN_RATE_RADPS),))
    truth = sim.make_truth(spec)
    _, out = _drive(truth, WindParams(), seed=4)
    assert out[-1].converged
    assert np.linalg.norm(out[-1].wind_ned_mps[:2] - np.array([5.657, 5.657])) < 0.5
    straight = sim.make_truth(sim.FlightSpec(duration_s=100.0, turns=()))
    _, out = _drive(straight, WindParams(), seed=4)
    assert not any(e.converged for e in out)


def test_invalid_and_outlier_inputs(calm_truth):
    params = WindParams(update_interval_s=0.0)
    state = wind_init(params, 0.0)
    state, _ = wind_step(state, WindInputs(np.array([18.0, 8.0]), 0.3), params, 0.2)
    state, est = wind_step(state, WindInputs(np.array([np.nan, 1.0]), 0.3), params, 0.2)
    assert state.n_invalid == 1 and state.n_fused == 1 and est.t_s == pytest.approx(0.4)
    state, _ = wind_step(state, WindInputs(np.array([18.0, 8.0]), math.nan), params, 0.2)
    assert state.n_invalid == 2
    state, _ = wind_step(state, WindInputs(np.array([180.0, 8.0]), 0.3), params, 0.2)
    assert state.n_gated == 1
    # A heading too uncertain to use is skipped, not fused.
    state, _ = wind_step(state, WindInputs(np.array([18.0, 8.0]), 0.3, 0.0, 0.5), params, 0.2)
    assert state.n_skipped == 1 and state.n_fused == 1
    with pytest.raises(ValueError):
        wind_step(state, WindInputs(np.array([18.0, 8.0]), 0.3), params, -0.1)


def test_wind_step_reproducible_and_pure(calm_truth):
    a_state, a = _drive(calm_truth, WindParams(), seed=9)
    b_state, b = _drive(calm_truth, WindParams(), seed=9)
    assert np.array_equal(np.array([e.wind_ned_mps for e in a]),
                          np.array([e.wind_ned_mps for e in b]))
    assert np.array_equal(a_state.P, b_state.P)


def test_wind_params_validated():
    assert from_mapping(WindParams, {}) == WindParams()
    with pytest.raises(ParameterError) as err:
        from_mapping(WindParams, {'wind_walk_mps_rts': -0.1})
    assert err.value.field_path == 'wind_walk_mps_rts'


# --------------------------------------------------------------- circle fit

def _circle(wind, airspeed, headings, noise, seed=0):
    rng = np.random.default_rng(seed)
    v = np.column_stack([wind[0] + airspeed * np.cos(headings),
                         wind[1] + airspeed * np.sin(headings)])
    return v + rng.normal(size=v.shape) * noise


def test_circle_fit_full_turn():
    v = _circle((3.0, 4.0), 15.0, np.linspace(0, 2 * np.pi, 60, endpoint=False), 0.3)
    fit = fit_wind_circle(v)
    assert fit.ok
    np.testing.assert_allclose(fit.wind_ned_mps, [3.0, 4.0, 0.0], atol=0.2)
    assert fit.airspeed_mps == pytest.approx(15.0, abs=0.15)
    assert fit.rms_residual_mps == pytest.approx(0.3, rel=0.3)
    assert fit.heading_span_rad > 0.9 * 2 * np.pi
    sig = np.sqrt(np.diag(fit.covariance))
    assert np.all(sig < 0.15) and np.all(sig > 0.01)
    est = wind_estimate_from_circle(fit, 12.0)
    assert est.converged and est.t_s == 12.0 and est.covariance.shape == (3, 3)


def test_circle_fit_needs_heading_spread():
    v = _circle((3.0, 4.0), 15.0, np.linspace(0, np.pi / 2, 30), 0.3)      # 90 deg only
    fit = fit_wind_circle(v)
    assert not fit.ok and fit.heading_span_rad < np.pi
    # Three quarters of a circle is enough with a 180 deg requirement; accepts (N, 3) and NaN rows.
    v = _circle((-2.0, 1.0), 12.0, np.linspace(0, 1.5 * np.pi, 40), 0.2)
    v3 = np.column_stack([v, np.full(len(v), 4.0)])
    v3[5] = np.nan
    fit = fit_wind_circle(v3)
    assert fit.ok and fit.n_samples == 39
    np.testing.assert_allclose(fit.wind_ned_mps[:2], [-2.0, 1.0], atol=0.3)
    assert not fit_wind_circle(v[:3]).ok
    assert not fit_wind_circle(np.zeros((0, 2))).ok


def test_circle_fit_seeds_the_filter():
    v = _circle((3.0, 4.0), 15.0, np.linspace(0, 2 * np.pi, 60, endpoint=False), 0.3)
    fit = fit_wind_circle(v)
    params = WindParams()
    state = wind_init(params, 5.0, initial=fit)
    state, est = wind_step(state, WindInputs(v[0], 0.0), params, 0.2)
    assert est.converged
    np.testing.assert_allclose(est.wind_ned_mps[:2], fit.wind_ned_mps[:2], atol=0.3)


def _circling(params, wind_of_t, *, duration_s=120.0, seed=3):
    """Circle at 6 deg/s, 15 m/s airspeed, in the wind ``wind_of_t(t)`` (N, E) [m/s];
    50 Hz inputs with 0.1 m/s and 1 deg noise.  Returns (state, [(t, estimate)])."""
    rng = np.random.default_rng(seed)
    state = wind_init(params, 0.0)
    out = []
    for k in range(1, int(duration_s * 50) + 1):
        t = k / 50.0
        psi = math.radians(6.0) * t
        vg = (np.asarray(wind_of_t(t)) + 15.0 * np.array([math.cos(psi), math.sin(psi)])
              + rng.normal(size=2) * 0.1)
        inputs = WindInputs(vg, psi + rng.normal() * math.radians(1.0), 0.1, math.radians(1.0))
        state, est = wind_step(state, inputs, params, t - state.t_s)
        out.append((t, est))
    return state, out


NEW_WIND_NE = (4.0, 10.0)


def _wind_step_at_60_s(t):
    return (0.0, 5.0) if t < 60.0 else NEW_WIND_NE


def test_a_wind_change_beyond_the_gate_reopens_the_covariance():
    """A 6.4 m/s step once the filter has converged: every sample fails the gate.  The
    filter reopens after ``reopen_after_rejections`` of them (5 s at 5 Hz) and follows
    the new wind within 10 s; without the reopening it stays frozen on the old one."""
    state, out = _circling(WindParams(), _wind_step_at_60_s)
    assert 1 <= state.n_reopened <= 3
    assert all(np.linalg.norm(e.wind_ned_mps[:2] - NEW_WIND_NE) < 0.5
               for t, e in out if t >= 70.0)
    before = [e for t, e in out if 40.0 <= t < 60.0]
    assert all(np.linalg.norm(e.wind_ned_mps[:2] - (0.0, 5.0)) < 0.7 for e in before)

    frozen, out = _circling(WindParams(reopen_after_rejections=10 ** 9), _wind_step_at_60_s)
    assert frozen.n_reopened == 0 and frozen.n_gated > 100
    assert all(np.linalg.norm(e.wind_ned_mps[:2] - (0.0, 5.0)) < 0.2
               for t, e in out if 60.0 <= t < 80.0)


def test_a_steady_wind_never_reopens():
    state, _ = _circling(WindParams(), lambda t: (0.0, 5.0))
    assert state.n_reopened == 0 and state.gated_run == 0
