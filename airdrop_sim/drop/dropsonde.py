"""A forecast profile made from the scenario's own mean wind, as a dropsonde released
just before the drop would give it, with the errors a forecast has.

The Dryden turbulence and the discrete gusts are not in it: a forecast knows the mean
wind, not the gusts of the day.  ``speed_scale`` and ``turn_deg`` put a known error into
it (a forecast 20 % too strong: 1.2; turned 20 deg clockwise in the direction it blows
from: 20).
"""

from __future__ import annotations

import dataclasses

from airdrop_sim.environment.mean_wind import shear_factor
from airdrop_sim.drop.release import wind_params
from airdrop_sim.scenario import Scenario, WindForecastSpec

__all__ = ['DEFAULT_HEIGHTS_M', 'dropsonde_forecast', 'with_dropsonde_forecast']

# the log law changes fastest near the ground: closer layers there
DEFAULT_HEIGHTS_M = (0.0, 2.0, 5.0, 10.0, 20.0, 35.0, 50.0, 75.0, 100.0, 150.0, 200.0,
                     300.0, 500.0, 1000.0, 2000.0)


def dropsonde_forecast(scenario: Scenario, heights_m=DEFAULT_HEIGHTS_M,
                       speed_scale: float = 1.0, turn_deg: float = 0.0) -> WindForecastSpec:
    """The scenario's mean wind at ``heights_m`` [m above the drop zone], its speed
    times ``speed_scale`` and its direction turned by ``turn_deg`` [deg]."""
    if not speed_scale >= 0.0:
        raise ValueError(f'speed_scale must be >= 0, got {speed_scale}')
    shear = wind_params(scenario, 1.0, 0).shear
    w = scenario.wind
    from_deg = (w.from_deg + turn_deg + 360.0) % 360.0
    return WindForecastSpec(
        height_m=tuple(float(h) for h in heights_m),
        from_deg=tuple(from_deg for _ in heights_m),
        speed_mps=tuple(round(speed_scale * w.speed_mps * shear_factor(shear, h), 3)
                        for h in heights_m))


def with_dropsonde_forecast(scenario: Scenario, **kw) -> Scenario:
    """``scenario`` with its ``wind_forecast`` made by `dropsonde_forecast`."""
    return dataclasses.replace(scenario, wind_forecast=dropsonde_forecast(scenario, **kw))
