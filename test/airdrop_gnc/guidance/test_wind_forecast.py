"""The mission's wind forecast: a profile by height, validated where it enters (the
drift-down flying on it is tested in ``test_drift_down.py``)."""
from __future__ import annotations

import pytest

from airdrop_gnc.guidance import Mission
from airdrop_gnc.guidance.wind_forecast import WindProfile
from airdrop_sim.params_io import ParameterError, from_mapping


def test_a_wind_from_the_west_blows_east_and_is_interpolated_between_heights():
    p = WindProfile.from_meteorological((0.0, 100.0), (270.0, 180.0), (4.0, 6.0))
    assert p.at(0.0) == pytest.approx((0.0, 4.0), abs=1e-12)
    assert p.at(100.0) == pytest.approx((6.0, 0.0), abs=1e-12)        # from the south
    assert p.at(25.0) == pytest.approx((1.5, 3.0), abs=1e-12)          # by component
    assert p.at(-5.0) == p.at(0.0) and p.at(500.0) == p.at(100.0)      # held at the ends


def test_the_mean_over_a_band_is_the_integral_of_the_profile():
    p = WindProfile.from_meteorological((0.0, 10.0, 100.0), (270.0,) * 3, (0.0, 5.0, 5.0))
    # 0-10 m: a ramp, mean 2.5; 10-100 m: 5
    assert p.mean_between(0.0, 10.0)[1] == pytest.approx(2.5)
    assert p.mean_between(0.0, 100.0)[1] == pytest.approx((2.5 * 10 + 5.0 * 90) / 100)
    assert p.mean_between(50.0, 300.0)[1] == pytest.approx(5.0)
    assert p.mean_between(5.0, 5.0) == p.at(5.0)


def test_no_forecast_is_none():
    assert Mission().wind_forecast() is None


@pytest.mark.parametrize('fields, where, what', [
    ({'wind_forecast_height_m': [0, 100], 'wind_forecast_from_deg': [270],
      'wind_forecast_speed_mps': [3, 5]}, 'wind_forecast_from_deg', 'one entry per'),
    ({'wind_forecast_height_m': [0, 100], 'wind_forecast_from_deg': [270, 270],
      'wind_forecast_speed_mps': [3]}, 'wind_forecast_speed_mps', 'one entry per'),
    ({'wind_forecast_height_m': [100, 50], 'wind_forecast_from_deg': [270, 270],
      'wind_forecast_speed_mps': [3, 5]}, 'wind_forecast_height_m', 'must increase'),
    ({'wind_forecast_height_m': [0], 'wind_forecast_from_deg': [270],
      'wind_forecast_speed_mps': [-1]}, 'wind_forecast_speed_mps[0]', '>= 0.0'),
    ({'wind_forecast_height_m': [0], 'wind_forecast_from_deg': [float('nan')],
      'wind_forecast_speed_mps': [3]}, 'wind_forecast_from_deg[0]', 'finite'),
])
def test_a_malformed_forecast_is_refused_with_its_field_named(fields, where, what):
    with pytest.raises(ParameterError) as err:
        from_mapping(Mission, fields)
    assert err.value.field_path == where and what in str(err.value), str(err.value)
