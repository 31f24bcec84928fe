"""Wind as a pure function of time and position: steady + shear + Dryden + gusts.

    v_air_ned(t, p) = steady_ne * shear(h) + R(psi) turb_uvw(t, h) + sum(gusts(t))

* p is a position in the drop-zone NED frame [m] (origin on the ground at
  `ground_altitude_m` above MSL), so h = -p[2] is the height AGL and the MSL
  altitude is ground_altitude_m - p[2] (see `heights`).
* The result is the velocity OF the air in NED [m/s]: a wind from north has
  a negative north component.
* Turbulence is generated in mean-wind axes (u along the direction the air
  moves, v to its right, w down) and rotated into NED by the mean-wind
  heading psi; in calm air (zero steady speed) u points north.

`make_wind_field` does all the work once (random draws, filtering); the
`WindField` it returns is immutable and its methods are pure.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks
from .dryden import DrydenTurbulence
from .gusts import DiscreteGust, gust_velocity_ned_mps
from .mean_wind import (
    ShearProfile, SteadyWind, shear_factor, shear_factor_many, steady_wind_ne_mps)
from .turbulence_field import TurbulenceField, make_turbulence_field

__all__ = ['WindField', 'WindParams', 'make_wind_field']


@dataclass(frozen=True, slots=True)
class WindParams:
    """Everything that defines a wind field.

    Attributes:
        steady: steady wind at the shear reference height.
        shear: log-law shear profile (or disabled).
        turbulence: Dryden settings; its `duration_s` bounds the valid time.
        gusts: tuple of discrete "1 - cosine" gusts (may be empty).
        seed: non-negative integer seed of the turbulence noise.
    """

    steady: SteadyWind
    shear: ShearProfile
    turbulence: DrydenTurbulence
    gusts: tuple[DiscreteGust, ...] = ()
    seed: int = 0

    def __post_init__(self) -> None:
        for name, kind in (('steady', SteadyWind), ('shear', ShearProfile),
                           ('turbulence', DrydenTurbulence)):
            if not isinstance(getattr(self, name), kind):
                raise ValueError(f'WindParams.{name} must be a {kind.__name__}, '
                                 f'got {getattr(self, name)!r}')
        if not isinstance(self.gusts, tuple) or not all(
                isinstance(g, DiscreteGust) for g in self.gusts):
            raise ValueError(
                f'WindParams.gusts must be a tuple of DiscreteGust, got {self.gusts!r}')
        if isinstance(self.seed, bool) or not isinstance(self.seed, (int, np.integer)) \
                or self.seed < 0:
            raise ValueError(f'WindParams.seed must be a non-negative int, got {self.seed!r}')


def _time_error(t_s: float, duration_s: float) -> ValueError:
    return ValueError(
        f't_s={t_s!r} is outside the wind field time range [0, {duration_s!r}] s; '
        f'build it with a longer DrydenTurbulence.duration_s (no wrap-around)')


@dataclass(frozen=True, eq=False)
class WindField:
    """Immutable wind field; build it with `make_wind_field`.

    Attributes:
        params: the parameters it was built from.
        ground_altitude_m: MSL elevation of the drop-zone origin [m].
        turbulence: the Dryden record, or None for level 'none'.
        steady_ne_mps: steady (north, east) air velocity at the reference height [m/s].
        mean_axes_cos_sin: (cos psi, sin psi) of the mean-wind heading psi.
    """

    params: WindParams
    ground_altitude_m: float
    turbulence: TurbulenceField | None
    steady_ne_mps: tuple[float, float]
    mean_axes_cos_sin: tuple[float, float]

    @property
    def duration_s(self) -> float:
        """Last valid query time [s]."""
        return self.params.turbulence.duration_s

    def velocity_ned(self, t_s: float, position_ned_m: np.ndarray) -> np.ndarray:
        """Air velocity NED [m/s], shape (3,), at time t_s [s] and a drop-zone NED position [m].

        Raises:
            ValueError: t_s outside [0, params.turbulence.duration_s] or NaN;
                NaN height.
        """
        t_s = float(t_s)
        if not 0.0 <= t_s <= self.params.turbulence.duration_s:
            raise _time_error(t_s, self.params.turbulence.duration_s)
        h = -float(position_ned_m[2])
        if h != h:
            raise ValueError(f'position_ned_m has a NaN down component: {position_ned_m!r}')
        k = shear_factor(self.params.shear, h)
        vn = self.steady_ne_mps[0] * k
        ve = self.steady_ne_mps[1] * k
        vd = 0.0
        if self.turbulence is not None:
            tu, tv, tw = self.turbulence.velocity_uvw_mps(t_s, h)
            cos_psi, sin_psi = self.mean_axes_cos_sin
            vn += cos_psi * tu - sin_psi * tv
            ve += sin_psi * tu + cos_psi * tv
            vd += tw
        if self.params.gusts:
            gn, ge, gd = gust_velocity_ned_mps(self.params.gusts, t_s)
            vn += gn
            ve += ge
            vd += gd
        return np.array((vn, ve, vd))

    def velocity_ned_many(self, t_s: float, positions_ned_m: np.ndarray) -> np.ndarray:
        """Air velocity NED [m/s] at one time t_s [s] for positions of shape (N, 3) [m]; (N, 3).

        Same numbers as `velocity_ned` per row. Numpy overhead makes this
        slower than per-point calls below roughly 20 points.
        """
        t_s = float(t_s)
        if not 0.0 <= t_s <= self.params.turbulence.duration_s:
            raise _time_error(t_s, self.params.turbulence.duration_s)
        pos = np.asarray(positions_ned_m, dtype=float).reshape(-1, 3)
        h = -pos[:, 2]
        if np.isnan(h).any():
            raise ValueError('positions_ned_m has NaN down components')
        k = shear_factor_many(self.params.shear, h)
        out = np.zeros((pos.shape[0], 3))
        out[:, 0] = self.steady_ne_mps[0] * k
        out[:, 1] = self.steady_ne_mps[1] * k
        if self.turbulence is not None:
            uvw = self.turbulence.velocity_uvw_many_mps(t_s, h)
            cos_psi, sin_psi = self.mean_axes_cos_sin
            out[:, 0] += cos_psi * uvw[:, 0] - sin_psi * uvw[:, 1]
            out[:, 1] += sin_psi * uvw[:, 0] + cos_psi * uvw[:, 1]
            out[:, 2] += uvw[:, 2]
        if self.params.gusts:
            out += gust_velocity_ned_mps(self.params.gusts, t_s)
        return out


def make_wind_field(params: WindParams, ground_altitude_m: float = 0.0) -> WindField:
    """Build the immutable wind field for `params`.

    Args:
        params: wind definition (validated at its construction).
        ground_altitude_m: MSL elevation of the drop-zone origin [m]; stored
            for converting positions to MSL altitude, the wind itself
            depends on height AGL only.
    """
    if not isinstance(params, WindParams):
        raise ValueError(f'params must be a WindParams, got {params!r}')
    ground = _checks.finite('make_wind_field', 'ground_altitude_m', ground_altitude_m)
    steady_n, steady_e = steady_wind_ne_mps(params.steady)
    if params.steady.speed_mps > 0.0:
        psi = math.atan2(steady_e, steady_n)
        axes = (math.cos(psi), math.sin(psi))
    else:
        axes = (1.0, 0.0)
    return WindField(
        params=params, ground_altitude_m=ground,
        turbulence=make_turbulence_field(params.turbulence, int(params.seed)),
        steady_ne_mps=(steady_n, steady_e), mean_axes_cos_sin=axes)
