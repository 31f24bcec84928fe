"""Dryden turbulence record: intensities, correlation time, reproducibility, ranges.

Statistical checks use a fixed seed, so they are deterministic; the
tolerances are several times the sampling uncertainty of the estimates
(record of about 1000 longitudinal time constants: ~2 % on a standard deviation).
"""
import dataclasses
import math

import numpy as np
import pytest

from airdrop_sim.environment import (
    TURBULENCE_HEIGHTS_M, DrydenTurbulence, dryden_scales, make_turbulence_field)
from airdrop_sim.environment.dryden_filters import lateral_autocorrelation

AIRSPEED_MPS = 10.0
PERIOD_S = 0.5
DURATION_S = 20_000.0
SEED = 2024
SIGMA_REL_TOL = 0.07        # sampling uncertainty ~0.02
TIME_CONSTANT_REL_TOL = 0.10


@pytest.fixture(scope='module', params=['light', 'moderate', 'severe'])
def field(request):
    return make_turbulence_field(
        DrydenTurbulence(request.param, AIRSPEED_MPS, DURATION_S, PERIOD_S), SEED)


def _series(f, times, h):
    return np.array([f.velocity_uvw_mps(t, h) for t in times])


def _acf(x, lags):
    x = x - x.mean()
    return np.array([np.mean(x[:x.size - k] * x[k:]) for k in lags]) / x.var()


def _sigmas(level, h):
    s = dryden_scales(level, h)
    return np.array([s.sigma_u_mps, s.sigma_v_mps, s.sigma_w_mps])


@pytest.mark.parametrize('h_m', [50.0, 304.8])
def test_standard_deviations_on_grid(field, h_m):
    times = np.arange(0.0, DURATION_S, PERIOD_S)
    std = _series(field, times, h_m).std(axis=0)
    np.testing.assert_allclose(std, _sigmas(field.params.level, h_m), rtol=SIGMA_REL_TOL)


def test_standard_deviations_between_samples_and_heights(field):
    # Mid-way in time and in ln(h) between the two lowest reference heights,
    # where dt = 0.5 s exceeds T_w = L_w / V = 0.4 s: plain bilinear
    # interpolation would give only ~75 % of sigma_w here.
    h_m = math.sqrt(TURBULENCE_HEIGHTS_M[0] * TURBULENCE_HEIGHTS_M[1])
    times = np.arange(0.0, DURATION_S - PERIOD_S, PERIOD_S) + 0.5 * PERIOD_S
    std = _series(field, times, h_m).std(axis=0)
    np.testing.assert_allclose(std, _sigmas(field.params.level, h_m), rtol=SIGMA_REL_TOL)


def test_longitudinal_correlation_time(field):
    h_m = 50.0
    t_u = dryden_scales(field.params.level, h_m).length_u_m / AIRSPEED_MPS    # ~20 s
    u = _series(field, np.arange(0.0, DURATION_S, PERIOD_S), h_m)[:, 0]
    lags = np.arange(int(3 * t_u / PERIOD_S))
    r = _acf(u, lags)
    k = int(np.argmax(r < math.exp(-1.0)))          # first lag below 1/e, interpolate
    e_fold_s = PERIOD_S * (k - 1 + (r[k - 1] - math.exp(-1.0)) / (r[k - 1] - r[k]))
    assert e_fold_s == pytest.approx(t_u, rel=TIME_CONSTANT_REL_TOL)


def test_lateral_and_vertical_correlation_shape(field):
    h_m = 50.0
    s = dryden_scales(field.params.level, h_m)
    vw = _series(field, np.arange(0.0, DURATION_S, PERIOD_S), h_m)[:, 1:]
    for col, length in ((0, s.length_v_m), (1, s.length_w_m)):
        t_c = length / AIRSPEED_MPS
        lags = np.array([1, 2, 4]) * max(1, round(0.5 * t_c / PERIOD_S))
        got = _acf(vw[:, col], lags)
        np.testing.assert_allclose(got, lateral_autocorrelation(lags * PERIOD_S / t_c), atol=0.06)


def test_coherent_in_height(field):
    times = np.arange(0.0, 4000.0, PERIOD_S)
    near = np.corrcoef(_series(field, times, 100.0)[:, 0], _series(field, times, 110.0)[:, 0])
    far = np.corrcoef(_series(field, times, 4.0)[:, 0], _series(field, times, 300.0)[:, 0])
    assert near[0, 1] > 0.97
    assert far[0, 1] < 0.8


def test_stationary_from_time_zero():
    # Filter states start from the joint stationary distribution: the
    # variance at t = 0 is already 1 (a zero start would give 0).
    p = DrydenTurbulence('moderate', AIRSPEED_MPS, 1.0, 0.05)
    first = np.array([make_turbulence_field(p, seed).unit_uvw[0] for seed in range(400)])
    std = first.std(axis=0)                # (heights, components)
    np.testing.assert_allclose(std, 1.0, atol=0.12)
    assert std.mean() == pytest.approx(1.0, abs=0.04)


def test_same_seed_identical_different_seed_differs():
    p = DrydenTurbulence('severe', 8.0, 120.0)
    a, b, c = (make_turbulence_field(p, s) for s in (5, 5, 6))
    assert np.array_equal(a.unit_uvw, b.unit_uvw)
    probe = [(t, h) for t in (0.0, 3.3, 57.123, 120.0) for h in (2.0, 40.0, 700.0)]
    assert [a.velocity_uvw_mps(*q) for q in probe] == [b.velocity_uvw_mps(*q) for q in probe]
    assert np.abs(a.unit_uvw - c.unit_uvw).max() > 1.0


def test_longer_record_keeps_its_prefix():
    short = make_turbulence_field(DrydenTurbulence('light', 6.0, 50.0), 9)
    long = make_turbulence_field(DrydenTurbulence('light', 6.0, 100.0), 9)
    n = short.unit_uvw.shape[0]
    np.testing.assert_allclose(long.unit_uvw[:n], short.unit_uvw, rtol=0, atol=1e-12)


def test_none_level_builds_nothing():
    assert make_turbulence_field(DrydenTurbulence('none', 10.0, 100.0), 1) is None


@pytest.mark.parametrize('t_s', [-1e-9, -5.0, 100.0001, 1e9, math.nan])
def test_time_outside_record_raises(t_s):
    f = make_turbulence_field(DrydenTurbulence('light', 10.0, 100.0), 1)
    with pytest.raises(ValueError, match=r'outside the turbulence record \[0, 100.0\] s'):
        f.velocity_uvw_mps(t_s, 50.0)
    with pytest.raises(ValueError, match='outside the turbulence record'):
        f.velocity_uvw_many_mps(t_s, np.array([50.0]))


def test_end_points_are_valid_and_nan_height_raises():
    f = make_turbulence_field(DrydenTurbulence('light', 10.0, 100.0, 0.3), 1)
    assert all(math.isfinite(x) for x in f.velocity_uvw_mps(100.0, 50.0))
    assert all(math.isfinite(x) for x in f.velocity_uvw_mps(0.0, 50.0))
    with pytest.raises(ValueError, match='NaN'):
        f.velocity_uvw_mps(1.0, math.nan)


def test_heights_clamped_outside_reference_range():
    f = make_turbulence_field(DrydenTurbulence('moderate', 10.0, 60.0), 3)
    for t in (0.0, 12.34, 60.0):
        assert f.velocity_uvw_mps(t, -5.0) == f.velocity_uvw_mps(t, 3.048)
        assert f.velocity_uvw_mps(t, 5000.0) == pytest.approx(f.velocity_uvw_mps(t, 304.8),
                                                              abs=1e-12)


def test_vectorised_matches_scalar():
    f = make_turbulence_field(DrydenTurbulence('severe', 7.0, 30.0, 0.1), 4)
    h = np.array([-1.0, 0.0, 2.0, 3.048, 4.0, 17.0, 99.9, 250.0, 304.8, 1200.0])
    for t in (0.0, 0.05, 13.37, 30.0):
        want = np.array([f.velocity_uvw_mps(t, x) for x in h])
        np.testing.assert_allclose(f.velocity_uvw_many_mps(t, h), want, rtol=0, atol=1e-12)


def test_field_is_immutable():
    f = make_turbulence_field(DrydenTurbulence('light', 10.0, 10.0), 1)
    assert not f.unit_uvw.flags.writeable
    assert not f.interval_cov.flags.writeable
    with pytest.raises(ValueError):
        f.unit_uvw[0, 0, 0] = 1.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        f.sigma_w_mps = 0.0
