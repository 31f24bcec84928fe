"""The shipped scenarios: each loads under its file's name, and `turbulent_light` is
`turbulent` with light turbulence and nothing else changed."""

import dataclasses

from airdrop_sim.scenario import load_scenario, scenario_names


def test_every_shipped_scenario_loads_under_its_own_name():
    names = scenario_names()
    assert {'calm', 'steady_wind', 'turbulent', 'turbulent_light'} <= set(names)
    for name in names:
        assert load_scenario(name).name == name


def test_turbulent_light_is_turbulent_with_light_turbulence():
    moderate = load_scenario('turbulent')
    light = load_scenario('turbulent_light')
    assert moderate.wind.turbulence == 'moderate'
    assert light.wind.turbulence == 'light'
    as_moderate = dataclasses.replace(
        light, name=moderate.name, description=moderate.description,
        wind=dataclasses.replace(light.wind, turbulence='moderate'))
    assert as_moderate == moderate
