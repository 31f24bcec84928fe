"""Steady wind conventions and the logarithmic shear profile."""
import math

import numpy as np
import pytest

from airdrop_sim.environment import (
    ShearProfile, SteadyWind, shear_factor, shear_factor_many, steady_wind_ne_mps)


@pytest.mark.parametrize('from_deg, north, east', [
    (0.0, -5.0, 0.0),       # from north: the air moves south
    (90.0, 0.0, -5.0),      # from east: moves west
    (180.0, 5.0, 0.0),      # from south: moves north
    (270.0, 0.0, 5.0),      # from west: moves east
    (-90.0, 0.0, 5.0),      # same as 270
    (45.0, -5.0 / math.sqrt(2.0), -5.0 / math.sqrt(2.0)),
])
def test_steady_wind_from_direction(from_deg, north, east):
    n, e = steady_wind_ne_mps(SteadyWind(speed_mps=5.0, from_deg=from_deg))
    assert n == pytest.approx(north, abs=1e-12)
    assert e == pytest.approx(east, abs=1e-12)


def test_shear_profile_values():
    s = ShearProfile(enabled=True)       # h_ref 6.096 m, z0 0.0457 m, top 300 m
    ln_ref = math.log(6.096 / 0.0457)
    assert shear_factor(s, 6.096) == pytest.approx(1.0, abs=1e-12)
    assert shear_factor(s, 2 * 6.096) == pytest.approx(1.0 + math.log(2.0) / ln_ref, abs=1e-12)
    assert shear_factor(s, 2 * 6.096) == pytest.approx(1.14165, abs=1e-5)
    assert shear_factor(s, 300.0) == pytest.approx(math.log(300.0 / 0.0457) / ln_ref, abs=1e-12)
    assert shear_factor(s, 300.0) == pytest.approx(1.79622, abs=1e-5)
    assert shear_factor(s, 1000.0) == shear_factor(s, 300.0)      # constant above the top
    assert shear_factor(s, 0.0457) == 0.0
    assert shear_factor(s, 0.01) == 0.0
    assert shear_factor(s, -3.0) == 0.0
    assert 0.0 < shear_factor(s, 0.05) < 0.02


def test_shear_disabled_is_uniform():
    s = ShearProfile(enabled=False)
    assert [shear_factor(s, h) for h in (-1.0, 0.0, 6.096, 1000.0)] == [1.0] * 4


def test_shear_many_agrees_with_scalar():
    s = ShearProfile(enabled=True, reference_height_m=10.0, roughness_length_m=0.1,
                     boundary_layer_top_m=200.0)
    h = np.array([-5.0, 0.0, 0.1, 0.2, 3.0, 10.0, 150.0, 200.0, 900.0])
    np.testing.assert_array_equal(shear_factor_many(s, h), [shear_factor(s, x) for x in h])


@pytest.mark.parametrize('kwargs, field', [
    (dict(speed_mps=-1.0, from_deg=0.0), 'SteadyWind.speed_mps'),
    (dict(speed_mps=math.nan, from_deg=0.0), 'SteadyWind.speed_mps'),
    (dict(speed_mps=3.0, from_deg=math.inf), 'SteadyWind.from_deg'),
    (dict(speed_mps='3', from_deg=0.0), 'SteadyWind.speed_mps'),
])
def test_steady_wind_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        SteadyWind(**kwargs)


@pytest.mark.parametrize('kwargs, field', [
    (dict(enabled=1), 'ShearProfile.enabled'),
    (dict(enabled=True, roughness_length_m=0.0), 'ShearProfile.roughness_length_m'),
    (dict(enabled=True, roughness_length_m=math.nan), 'ShearProfile.roughness_length_m'),
    (dict(enabled=True, reference_height_m=-6.0), 'ShearProfile.reference_height_m'),
    (dict(enabled=True, reference_height_m=0.04), 'ShearProfile.reference_height_m'),
    (dict(enabled=True, boundary_layer_top_m=5.0), 'ShearProfile.boundary_layer_top_m'),
    (dict(enabled=True, boundary_layer_top_m=-300.0), 'ShearProfile.boundary_layer_top_m'),
])
def test_shear_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        ShearProfile(**kwargs)
