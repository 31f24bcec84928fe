"""The scenario's wind forecast: validated with the field named, carried into the
mission, and made from the scenario's own mean wind (a dropsonde's) with a known error."""
from __future__ import annotations

import math

import pytest

from airdrop_sim.drop.dropsonde import dropsonde_forecast, with_dropsonde_forecast
from airdrop_sim.drop.run import drop_setup
from airdrop_sim.environment.mean_wind import shear_factor
from airdrop_sim.drop.release import wind_params
from airdrop_sim.model.presets import load_params
from airdrop_sim.params_io import ParameterError, from_mapping, to_mapping
from airdrop_sim.scenario import Scenario, load_scenario


def test_the_dropsonde_profile_is_the_scenario_mean_wind():
    scenario = load_scenario('turbulent')
    spec = dropsonde_forecast(scenario)
    shear = wind_params(scenario, 1.0, 0).shear
    for h, d, s in zip(spec.height_m, spec.from_deg, spec.speed_mps):
        assert d == pytest.approx(scenario.wind.from_deg)
        assert s == pytest.approx(scenario.wind.speed_mps * shear_factor(shear, h), abs=1e-3)
    assert spec.speed_mps[0] == 0.0 and max(spec.speed_mps) == pytest.approx(7.0)
    # the guidance's profile blows east at the speed of the log law
    profile = with_dropsonde_forecast(scenario).wind_forecast
    mission = drop_setup(load_params('snowflake'),
                         with_dropsonde_forecast(scenario)).mission
    assert mission.wind_forecast_speed_mps == profile.speed_mps
    wind = mission.wind_forecast().at(300.0)
    assert wind == pytest.approx((0.0, 7.0), abs=1e-9)


def test_a_forecast_error_scales_and_turns_it():
    scenario = load_scenario('steady_wind')
    spec = dropsonde_forecast(scenario, speed_scale=1.2, turn_deg=20.0)
    assert all(s == pytest.approx(1.2 * scenario.wind.speed_mps) for s in spec.speed_mps)
    assert all(d == pytest.approx((scenario.wind.from_deg + 20.0) % 360.0)
               for d in spec.from_deg)
    with pytest.raises(ValueError, match='speed_scale'):
        dropsonde_forecast(scenario, speed_scale=math.nan)


def test_without_a_forecast_the_mission_has_none():
    assert drop_setup(load_params('snowflake'), load_scenario('turbulent')).mission \
        .wind_forecast() is None


def test_a_scenario_with_a_malformed_forecast_is_refused_with_the_field_named():
    data = to_mapping(load_scenario('turbulent'))
    data['wind_forecast'] = {'height_m': [0, 300], 'from_deg': [270, 270], 'speed_mps': [4]}
    with pytest.raises(ParameterError) as err:
        from_mapping(Scenario, data)
    assert err.value.field_path == 'wind_forecast.speed_mps', str(err.value)
    data['wind_forecast'] = {'height_m': [300, 0], 'from_deg': [270, 270],
                             'speed_mps': [4, 7]}
    with pytest.raises(ParameterError) as err:
        from_mapping(Scenario, data)
    assert err.value.field_path == 'wind_forecast.height_m', str(err.value)
    assert 'must increase' in str(err.value)


def test_the_commands_tell_the_mission_the_dropsonde_profile(fake_flying, capsys):
    """``--dropsonde SCALE,TURN_DEG`` replaces the scenario's forecast with its own mean
    wind, scaled and turned, and the batch's JSON says so; a bad value is refused."""
    import json

    from airdrop_sim.cli import batch as batch_cli
    from airdrop_sim.cli import sim as sim_cli
    seen = {}
    fake_flying(lambda seed: 10.0, seen)
    assert batch_cli.main(['--scenario', 'turbulent', '--seeds', '0-1', '--json',
                           '--dropsonde', '1.2,20']) == 0
    out = json.loads(capsys.readouterr().out)
    assert out['dropsonde'] == [1.2, 20.0] and out['scenario'] == 'turbulent'
    assert seen['scenario'].wind_forecast == dropsonde_forecast(
        load_scenario('turbulent'), speed_scale=1.2, turn_deg=20.0)
    assert batch_cli.main(['--scenario', 'turbulent', '--seeds', '0', '--json']) == 0
    assert json.loads(capsys.readouterr().out)['dropsonde'] is None
    assert seen['scenario'].wind_forecast.height_m == ()
    for bad in ('1.2', '1.2,20,3', '-1,0', '1,200', 'x,1'):
        with pytest.raises(SystemExit):
            sim_cli.main(['--dropsonde', bad])
        assert 'SCALE,TURN_DEG' in capsys.readouterr().err, bad
