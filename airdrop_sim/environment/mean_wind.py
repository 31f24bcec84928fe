"""Mean (steady) wind: speed and direction, and the logarithmic shear profile.

Conventions:

* `SteadyWind.from_deg` is meteorological: the direction the wind blows
  FROM, degrees clockwise from true north. The air itself moves toward
  ``from_deg + 180``; a wind from north (0 deg) has a negative north
  velocity component, a wind from west (270 deg) a positive east one.
* Heights are above ground level (AGL) [m]; see `heights`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import _checks

__all__ = ['ShearProfile', 'SteadyWind', 'shear_factor', 'shear_factor_many',
           'steady_wind_ne_mps']


@dataclass(frozen=True, slots=True)
class SteadyWind:
    """Steady horizontal wind at the shear reference height.

    Attributes:
        speed_mps: horizontal wind speed [m/s], >= 0. With shear enabled this
            is the speed at `ShearProfile.reference_height_m`; without shear it
            is the speed at every height.
        from_deg: direction the wind blows FROM [deg], clockwise from north
            (meteorological convention); any finite value, taken modulo 360.
    """

    speed_mps: float
    from_deg: float

    def __post_init__(self) -> None:
        _checks.non_negative('SteadyWind', 'speed_mps', self.speed_mps)
        _checks.finite('SteadyWind', 'from_deg', self.from_deg)


@dataclass(frozen=True, slots=True)
class ShearProfile:
    """Logarithmic wind-shear law (MIL-F-8785C / MIL-HDBK-1797 form).

    W(h) = W_ref ln(h / z0) / ln(h_ref / z0) for z0 < h <= h_top,
    W(h_top) above the boundary-layer top, and 0 at or below z0; h is the
    height AGL. With ``enabled=False`` the steady wind is uniform in height.

    Attributes:
        enabled: apply the profile (True) or keep the wind uniform (False).
        reference_height_m: height AGL where the steady speed is given [m];
            default 20 ft = 6.096 m. Must exceed `roughness_length_m`.
        roughness_length_m: surface roughness z0 [m], > 0; default
            0.15 ft = 0.0457 m (Category C terminal flight phase).
        boundary_layer_top_m: height AGL above which the speed is held
            constant [m]; must be >= `reference_height_m`.
    """

    enabled: bool
    reference_height_m: float = 6.096
    roughness_length_m: float = 0.0457
    boundary_layer_top_m: float = 300.0

    def __post_init__(self) -> None:
        if not isinstance(self.enabled, bool):
            raise ValueError(f'ShearProfile.enabled must be a bool, got {self.enabled!r}')
        z0 = _checks.positive('ShearProfile', 'roughness_length_m', self.roughness_length_m)
        h_ref = _checks.positive('ShearProfile', 'reference_height_m', self.reference_height_m)
        top = _checks.positive('ShearProfile', 'boundary_layer_top_m', self.boundary_layer_top_m)
        if h_ref <= z0:
            raise ValueError(
                f'ShearProfile.reference_height_m ({h_ref!r}) must exceed '
                f'roughness_length_m ({z0!r})')
        if top < h_ref:
            raise ValueError(
                f'ShearProfile.boundary_layer_top_m ({top!r}) must be >= '
                f'reference_height_m ({h_ref!r})')


def shear_factor(shear: ShearProfile, height_agl_m: float) -> float:
    """Ratio W(h) / W_ref [-] of the log-law profile at a height AGL [m].

    1 everywhere when the profile is disabled; 0 at or below the roughness
    length (and for any negative height); constant above the boundary-layer top.
    """
    if not shear.enabled:
        return 1.0
    z0 = shear.roughness_length_m
    h = min(height_agl_m, shear.boundary_layer_top_m)
    if not h > z0:      # also catches NaN
        return 0.0
    return math.log(h / z0) / math.log(shear.reference_height_m / z0)


def shear_factor_many(shear: ShearProfile, heights_agl_m: np.ndarray) -> np.ndarray:
    """Vectorised `shear_factor` over an array of heights AGL [m]; same shape."""
    h = np.asarray(heights_agl_m, dtype=float)
    if not shear.enabled:
        return np.ones_like(h)
    z0 = shear.roughness_length_m
    hs = np.minimum(h, shear.boundary_layer_top_m)
    above = hs > z0
    ratio = np.log(np.where(above, hs, z0) / z0) / math.log(shear.reference_height_m / z0)
    return np.where(above, ratio, 0.0)


def steady_wind_ne_mps(steady: SteadyWind) -> tuple[float, float]:
    """(north, east) velocity of the air [m/s] for a steady wind, before shear.

    The air moves toward ``from_deg + 180``:
    north = -speed cos(from), east = -speed sin(from).
    """
    from_rad = math.radians(steady.from_deg)
    return (-steady.speed_mps * math.cos(from_rad), -steady.speed_mps * math.sin(from_rad))
