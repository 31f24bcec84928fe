"""MIL-F-8785C low-altitude Dryden parameters and their validation."""
import math

import pytest

from airdrop_sim.environment import DrydenTurbulence, dryden_scales, w20_mps

KT = 1852.0 / 3600.0


@pytest.mark.parametrize('level, w20_kt', [('none', 0.0), ('light', 15.0),
                                           ('moderate', 30.0), ('severe', 45.0)])
def test_w20(level, w20_kt):
    assert w20_mps(level) == pytest.approx(w20_kt * KT, abs=1e-12)


def test_moderate_at_100_ft():
    # Hand-worked: h = 100 ft, 0.177 + 0.0823 = 0.2593; 0.2593^0.4 = 0.58280,
    # 0.2593^1.2 = 0.19795; sigma_w = 3.0 kt = 1.5433 m/s.
    s = dryden_scales('moderate', 30.48)
    assert s.sigma_w_mps == pytest.approx(1.54333, abs=1e-5)
    assert s.sigma_u_mps == pytest.approx(2.6481, abs=1e-4)
    assert s.sigma_v_mps == s.sigma_u_mps
    assert s.length_w_m == pytest.approx(30.48, abs=1e-12)
    assert s.length_u_m == pytest.approx(153.98, abs=0.01)     # 505.2 ft
    assert s.length_v_m == s.length_u_m


@pytest.mark.parametrize('level', ['light', 'moderate', 'severe'])
def test_isotropic_at_1000_ft_and_held_above(level):
    s = dryden_scales(level, 304.8)
    assert s.sigma_u_mps == pytest.approx(s.sigma_w_mps, rel=1e-12)
    assert s.length_u_m == pytest.approx(304.8, rel=1e-12)
    assert s.length_w_m == pytest.approx(304.8, rel=1e-12)
    assert dryden_scales(level, 2000.0) == s


def test_clamped_at_10_ft():
    s = dryden_scales('severe', 0.5)
    assert s == dryden_scales('severe', 3.048) == dryden_scales('severe', -20.0)
    assert s.length_w_m == pytest.approx(3.048)
    # sigma_u = sigma_w / (0.177 + 0.00823)^0.4; L_u = 10 ft / (0.18523)^1.2
    assert s.sigma_u_mps / s.sigma_w_mps == pytest.approx(0.18523 ** -0.4, rel=1e-6)
    assert s.length_u_m == pytest.approx(3.048 / 0.18523 ** 1.2, rel=1e-6)


def test_none_level_has_zero_intensity():
    s = dryden_scales('none', 50.0)
    assert (s.sigma_u_mps, s.sigma_v_mps, s.sigma_w_mps) == (0.0, 0.0, 0.0)


def test_scales_reject_bad_input():
    with pytest.raises(ValueError, match='extreme'):
        dryden_scales('extreme', 10.0)
    with pytest.raises(ValueError, match='height_agl_m'):
        dryden_scales('light', math.nan)


@pytest.mark.parametrize('kwargs, field', [
    (dict(level='extreme', airspeed_mps=10.0, duration_s=10.0), 'DrydenTurbulence.level'),
    (dict(level='Light', airspeed_mps=10.0, duration_s=10.0), 'DrydenTurbulence.level'),
    (dict(level='light', airspeed_mps=0.0, duration_s=10.0), 'DrydenTurbulence.airspeed_mps'),
    (dict(level='light', airspeed_mps=-3.0, duration_s=10.0), 'DrydenTurbulence.airspeed_mps'),
    (dict(level='light', airspeed_mps=math.nan, duration_s=10.0), 'DrydenTurbulence.airspeed_mps'),
    (dict(level='light', airspeed_mps=10.0, duration_s=-1.0), 'DrydenTurbulence.duration_s'),
    (dict(level='light', airspeed_mps=10.0, duration_s=math.inf), 'DrydenTurbulence.duration_s'),
    (dict(level='light', airspeed_mps=10.0, duration_s=10.0, sample_period_s=0.0),
     'DrydenTurbulence.sample_period_s'),
    (dict(level='light', airspeed_mps=10.0, duration_s=10.0, sample_period_s=11.0),
     'DrydenTurbulence.sample_period_s'),
    (dict(level='light', airspeed_mps=10.0, duration_s=1e6, sample_period_s=0.01),
     'DrydenTurbulence.duration_s / sample_period_s'),
])
def test_turbulence_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        DrydenTurbulence(**kwargs)
