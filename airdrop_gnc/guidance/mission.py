"""The mission injected into the master controller before release (seed 002 §4.3.1 (3))."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from airdrop_gnc.guidance.wind_forecast import WindProfile
from airdrop_sim.params_io import check_profile, spec


def _f(default=None, **kw):
    if default is None:
        return field(metadata=spec(**kw))
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class Mission:
    """Target, loiter ("hovering") point and the figures guidance plans with.

    Points are (north, east) in the drop-zone NED frame [m], on the ground.  The wind
    forecast (a forecast or dropsonde profile, meteorological: blowing from, clockwise
    from north) is three parallel arrays, empty when there is none.
    """

    target_ne_m: tuple[float, float] = _f((0.0, 0.0))
    loiter_ne_m: tuple[float, float] = _f((0.0, 0.0), doc='hovering point, usually the target')
    loiter_radius_m: float = _f(150.0, gt=0.0)
    expected_glide_ratio: float = _f(4.0, gt=0.5, le=10.0)
    final_approach_length_m: float = _f(300.0, gt=0.0)
    flare_height_m: float = _f(8.0, ge=0.0)
    navigation_mode: str = _f('ins_gnss', choices=('ins_gnss', 'gnss_only'))
    control_mode: str = _f('auto', choices=('auto', 'ground'))
    wind_forecast_height_m: tuple[float, ...] = _f(
        (), ge=0.0, le=15000.0, doc='heights of the forecast profile above the drop zone, '
                                    'increasing [m]')
    wind_forecast_from_deg: tuple[float, ...] = _f(
        (), ge=-360.0, le=360.0, doc='forecast wind direction at each height, blowing from, '
                                     'clockwise from north [deg]')
    wind_forecast_speed_mps: tuple[float, ...] = _f(
        (), ge=0.0, le=40.0, doc='forecast wind speed at each height [m/s]')

    def __post_init__(self):
        check_profile('wind_forecast_height_m', self.wind_forecast_height_m,
                      wind_forecast_from_deg=self.wind_forecast_from_deg,
                      wind_forecast_speed_mps=self.wind_forecast_speed_mps)

    def wind_forecast(self) -> WindProfile | None:
        """The forecast profile, or None when the mission has none."""
        return self._wind_profile

    @cached_property
    def _wind_profile(self) -> WindProfile | None:
        # built once per mission, not at every guidance step
        return WindProfile.from_meteorological(self.wind_forecast_height_m,
                                               self.wind_forecast_from_deg,
                                               self.wind_forecast_speed_mps)
