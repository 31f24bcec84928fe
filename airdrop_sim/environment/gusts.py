"""Discrete gusts: the MIL-F-8785C "1 - cosine" shape, in time.

A gust starting at t0 with duration d and amplitude vector A (NED) adds

    v(t) = A/2 (1 - cos(2 pi (t - t0) / d))   for t0 <= t <= t0 + d,

and nothing outside that window: the full-cosine pulse rises from zero to
A at mid-duration and returns to zero (the ramp-and-hold variant, which stays
at A, is not implemented; chain a long gust or change the steady wind for
that). The gust is uniform in space, a pure function of time.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from . import _checks

__all__ = ['DiscreteGust', 'gust_velocity_ned_mps']


@dataclass(frozen=True, slots=True)
class DiscreteGust:
    """One "1 - cosine" gust.

    Attributes:
        start_s: simulation time at which the gust begins [s] (finite).
        duration_s: length of the pulse [s], > 0; the peak is at mid-duration.
        amplitude_ned_mps: peak gust velocity of the air (north, east, down) [m/s].
    """

    start_s: float
    duration_s: float
    amplitude_ned_mps: tuple[float, float, float]

    def __post_init__(self) -> None:
        _checks.finite('DiscreteGust', 'start_s', self.start_s)
        _checks.positive('DiscreteGust', 'duration_s', self.duration_s)
        amp = self.amplitude_ned_mps
        if not isinstance(amp, tuple) or len(amp) != 3:
            raise ValueError(
                f'DiscreteGust.amplitude_ned_mps must be a tuple of 3 numbers, got {amp!r}')
        for i, a in enumerate(amp):
            _checks.finite('DiscreteGust', f'amplitude_ned_mps[{i}]', a)


def gust_velocity_ned_mps(gusts: tuple[DiscreteGust, ...],
                          t_s: float) -> tuple[float, float, float]:
    """Sum of the gust velocities of the air at time `t_s` [s]: (north, east, down) [m/s].

    Plain floats, so the wind field's per-step path allocates nothing here.
    """
    vn = ve = vd = 0.0
    for g in gusts:
        x = (t_s - g.start_s) / g.duration_s
        if 0.0 <= x <= 1.0:
            s = 0.5 * (1.0 - math.cos(2.0 * math.pi * x))
            an, ae, ad = g.amplitude_ned_mps
            vn += s * an
            ve += s * ae
            vd += s * ad
    return vn, ve, vd
