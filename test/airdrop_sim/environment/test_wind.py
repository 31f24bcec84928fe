"""The composed wind field: conventions, composition, ranges, validation."""
import dataclasses
import math

import numpy as np
import pytest

from airdrop_sim.environment import (
    DiscreteGust, DrydenTurbulence, ShearProfile, SteadyWind, WindParams, altitude_msl_m,
    gust_velocity_ned_mps, height_agl_m, make_wind_field, shear_factor)

CALM_TURB = DrydenTurbulence('none', airspeed_mps=10.0, duration_s=600.0)
NO_SHEAR = ShearProfile(enabled=False)


def _wind(steady=SteadyWind(5.0, 0.0), shear=NO_SHEAR, turbulence=CALM_TURB, gusts=(), seed=1):
    return make_wind_field(WindParams(steady, shear, turbulence, gusts, seed))


def _at(h_m, north=0.0, east=0.0):
    return np.array([north, east, -h_m])


def test_from_north_blows_south():
    v = _wind(SteadyWind(5.0, 0.0)).velocity_ned(10.0, _at(100.0))
    np.testing.assert_allclose(v, [-5.0, 0.0, 0.0], atol=1e-12)
    assert v.shape == (3,) and v.dtype == np.float64


def test_from_west_blows_east():
    v = _wind(SteadyWind(7.0, 270.0)).velocity_ned(0.0, _at(100.0, 30.0, -40.0))
    np.testing.assert_allclose(v, [0.0, 7.0, 0.0], atol=1e-12)


def test_wind_does_not_depend_on_horizontal_position_or_time_without_turbulence():
    w = _wind(SteadyWind(4.0, 135.0), ShearProfile(True))
    ref = w.velocity_ned(0.0, _at(50.0))
    for t, n, e in ((1.0, 1e3, -2e3), (599.0, -5.0, 7.0)):
        np.testing.assert_array_equal(w.velocity_ned(t, _at(50.0, n, e)), ref)


def test_shear_uses_height_above_ground_from_down_component():
    shear = ShearProfile(True)
    w = _wind(SteadyWind(10.0, 180.0), shear)      # from south: +north
    assert w.velocity_ned(0.0, _at(6.096))[0] == pytest.approx(10.0, abs=1e-12)
    assert w.velocity_ned(0.0, _at(12.192))[0] == pytest.approx(11.4165, abs=1e-4)
    assert w.velocity_ned(0.0, _at(300.0))[0] == pytest.approx(17.9622, abs=1e-4)
    assert w.velocity_ned(0.0, _at(1500.0))[0] == pytest.approx(17.9622, abs=1e-4)
    assert w.velocity_ned(0.0, _at(0.02))[0] == 0.0
    assert w.velocity_ned(0.0, np.array([0.0, 0.0, 1.0]))[0] == 0.0   # below ground


def test_level_none_gives_exactly_zero_turbulence():
    steady, shear = SteadyWind(6.0, 200.0), ShearProfile(True)
    w = _wind(steady, shear, seed=123)
    assert w.turbulence is None
    n, e = -6.0 * math.cos(math.radians(200.0)), -6.0 * math.sin(math.radians(200.0))
    for t in np.linspace(0.0, 600.0, 7):
        for h in (0.01, 3.0, 45.0, 280.0, 900.0):
            k = shear_factor(shear, h)
            v = w.velocity_ned(t, _at(h))
            assert v[2] == 0.0
            assert (v[0], v[1]) == (n * k, e * k)


@pytest.mark.parametrize('from_deg, speed, rotate', [
    (270.0, 5.0, lambda u, v: (-v, u)),     # air moves east: u -> east, v -> south
    (0.0, 5.0, lambda u, v: (-u, -v)),      # air moves south
    (123.0, 0.0, lambda u, v: (u, v)),      # calm air: u along north
])
def test_turbulence_rotated_from_mean_wind_axes(from_deg, speed, rotate):
    turb = DrydenTurbulence('moderate', 10.0, 60.0)
    steady = SteadyWind(speed, from_deg)
    w = _wind(steady, NO_SHEAR, turb, seed=42)
    calm = _wind(steady, NO_SHEAR, CALM_TURB, seed=42)
    for t, h in ((0.0, 20.0), (17.3, 150.0), (60.0, 3.0)):
        u, v, d = w.turbulence.velocity_uvw_mps(t, h)
        got = w.velocity_ned(t, _at(h)) - calm.velocity_ned(t, _at(h))
        np.testing.assert_allclose(got, [*rotate(u, v), d], atol=1e-12)
        assert np.linalg.norm(got) > 0.0


def test_gusts_are_added():
    gusts = (DiscreteGust(10.0, 4.0, (1.0, -2.0, 0.5)), DiscreteGust(11.0, 1.0, (0.0, 3.0, 0.0)))
    with_g = _wind(SteadyWind(5.0, 90.0), gusts=gusts)
    without = _wind(SteadyWind(5.0, 90.0))
    for t in (0.0, 10.0, 11.5, 12.0, 13.7, 14.0, 20.0):
        diff = with_g.velocity_ned(t, _at(80.0)) - without.velocity_ned(t, _at(80.0))
        np.testing.assert_allclose(diff, gust_velocity_ned_mps(gusts, t), atol=1e-12)
    # At t = 12 s the first gust peaks and the second has just ended.
    peak = with_g.velocity_ned(12.0, _at(80.0)) - without.velocity_ned(12.0, _at(80.0))
    np.testing.assert_allclose(peak, [1.0, -2.0, 0.5], atol=1e-12)


def test_many_matches_single():
    turb = DrydenTurbulence('severe', 9.0, 100.0, 0.05)
    gusts = (DiscreteGust(40.0, 10.0, (2.0, 1.0, -1.0)),)
    w = _wind(SteadyWind(8.0, 300.0), ShearProfile(True), turb, gusts, seed=77)
    rng = np.random.default_rng(0)
    pos = np.column_stack([rng.uniform(-500, 500, 64), rng.uniform(-500, 500, 64),
                           -rng.uniform(-2.0, 800.0, 64)])
    for t in (0.0, 42.42, 45.0, 100.0):
        want = np.array([w.velocity_ned(t, p) for p in pos])
        np.testing.assert_allclose(w.velocity_ned_many(t, pos), want, rtol=0, atol=1e-12)


@pytest.mark.parametrize('level', ['none', 'light'])
@pytest.mark.parametrize('t_s', [-0.001, 600.001, math.nan, math.inf])
def test_time_outside_range_raises(level, t_s):
    w = _wind(turbulence=DrydenTurbulence(level, 10.0, 600.0))
    with pytest.raises(ValueError, match=r'outside the wind field time range \[0, 600.0\] s'):
        w.velocity_ned(t_s, _at(10.0))
    with pytest.raises(ValueError, match='outside the wind field time range'):
        w.velocity_ned_many(t_s, _at(10.0)[None, :])


def test_nan_position_raises():
    w = _wind(turbulence=DrydenTurbulence('light', 10.0, 10.0))
    with pytest.raises(ValueError, match='NaN'):
        w.velocity_ned(1.0, np.array([0.0, 0.0, math.nan]))
    with pytest.raises(ValueError, match='NaN'):
        w.velocity_ned_many(1.0, np.array([[0.0, 0.0, math.nan]]))


def test_same_seed_same_wind_different_seed_different():
    turb = DrydenTurbulence('moderate', 10.0, 30.0)
    a, b, c = (_wind(SteadyWind(3.0, 45.0), ShearProfile(True), turb, seed=s) for s in (3, 3, 4))
    probe = [(t, _at(h)) for t in (0.0, 7.7, 30.0) for h in (5.0, 60.0)]
    for t, p in probe:
        np.testing.assert_array_equal(a.velocity_ned(t, p), b.velocity_ned(t, p))
    assert max(np.abs(a.velocity_ned(t, p) - c.velocity_ned(t, p)).max() for t, p in probe) > 0.1


def test_field_and_params_are_frozen():
    w = _wind()
    with pytest.raises(dataclasses.FrozenInstanceError):
        w.ground_altitude_m = 5.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        w.params.seed = 2


def test_height_conventions():
    p = np.array([10.0, -3.0, -250.0])
    assert height_agl_m(p) == 250.0
    assert altitude_msl_m(p, ground_altitude_m=1200.0) == 1450.0
    assert make_wind_field(WindParams(SteadyWind(1.0, 0.0), NO_SHEAR, CALM_TURB),
                           ground_altitude_m=1200.0).ground_altitude_m == 1200.0


@pytest.mark.parametrize('kwargs, field', [
    (dict(gusts=[DiscreteGust(0.0, 1.0, (0.0, 0.0, 0.0))]), 'WindParams.gusts'),
    (dict(gusts=(1.0,)), 'WindParams.gusts'),
    (dict(seed=-1), 'WindParams.seed'),
    (dict(seed=1.5), 'WindParams.seed'),
    (dict(seed=True), 'WindParams.seed'),
    (dict(steady=(5.0, 0.0)), 'WindParams.steady'),
    (dict(shear=True), 'WindParams.shear'),
    (dict(turbulence='light'), 'WindParams.turbulence'),
])
def test_wind_params_validation(kwargs, field):
    base = dict(steady=SteadyWind(5.0, 0.0), shear=NO_SHEAR, turbulence=CALM_TURB)
    base.update(kwargs)
    with pytest.raises(ValueError, match=field):
        WindParams(**base)


def test_make_wind_field_validation():
    params = WindParams(SteadyWind(5.0, 0.0), NO_SHEAR, CALM_TURB)
    with pytest.raises(ValueError, match='ground_altitude_m'):
        make_wind_field(params, ground_altitude_m=math.nan)
    with pytest.raises(ValueError, match='params'):
        make_wind_field({'steady': None})
