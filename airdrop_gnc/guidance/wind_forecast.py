"""A forecast mean wind profile: the wind the mission was told to expect, by height.

The profile is given at heights above the drop zone as meteorological wind (the
direction it blows from, clockwise from north, and its speed), as a forecast or a
dropsonde gives it.  Between heights it is interpolated linearly in its north and east
components; below the lowest and above the highest it is held.  Winds here are the
velocity of the air, (north, east) [m/s].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from airdrop_sim.params_io import check_profile

__all__ = ['WindProfile']


@dataclass(frozen=True)
class WindProfile:
    """A forecast profile.

    Attributes:
        height_m: heights above the drop zone [m], increasing.
        wind_ne_mps: the air's velocity (north, east) at each height [m/s].
    """

    height_m: tuple[float, ...]
    wind_ne_mps: tuple[tuple[float, float], ...]

    @classmethod
    def from_meteorological(cls, height_m, from_deg, speed_mps) -> 'WindProfile | None':
        """The profile of three parallel arrays; None for an empty forecast;
        ParameterError (a ValueError) when they do not make a profile."""
        check_profile('wind_forecast_height_m', height_m, wind_forecast_from_deg=from_deg,
                      wind_forecast_speed_mps=speed_mps)
        if not height_m:
            return None
        # a wind from 270 deg (west) blows east: velocity along from_deg + 180
        winds = tuple((-s * math.cos(math.radians(d)), -s * math.sin(math.radians(d)))
                      for d, s in zip(from_deg, speed_mps))
        return cls(tuple(float(h) for h in height_m), winds)

    def at(self, height_m: float) -> tuple[float, float]:
        """The forecast wind at ``height_m`` above the drop zone [m] (held beyond the ends)."""
        hs, ws = self.height_m, self.wind_ne_mps
        if height_m <= hs[0]:
            return ws[0]
        if height_m >= hs[-1]:
            return ws[-1]
        lo, hi = 0, len(hs) - 1
        while hi - lo > 1:
            mid = (lo + hi) // 2
            if hs[mid] <= height_m:
                lo = mid
            else:
                hi = mid
        a = (height_m - hs[lo]) / (hs[hi] - hs[lo])
        return (ws[lo][0] + a * (ws[hi][0] - ws[lo][0]),
                ws[lo][1] + a * (ws[hi][1] - ws[lo][1]))

    def mean_between(self, low_m: float, high_m: float) -> tuple[float, float]:
        """The mean forecast wind over heights ``low_m`` to ``high_m`` [m], uniform in
        height (in time, at a steady sink): the wind a descent between them meets.
        Exact for the piecewise-linear profile."""
        if high_m <= low_m:
            return self.at(low_m)
        # the trapezoid rule is exact between breakpoints
        cuts = [low_m] + [h for h in self.height_m if low_m < h < high_m] + [high_m]
        n = e = 0.0
        for a, b in zip(cuts[:-1], cuts[1:]):
            wa, wb = self.at(a), self.at(b)
            n += 0.5 * (wa[0] + wb[0]) * (b - a)
            e += 0.5 * (wa[1] + wb[1]) * (b - a)
        span = high_m - low_m
        return n / span, e / span
