"""Dryden turbulence parameters: MIL-F-8785C low-altitude intensities and scales.

Low-altitude model (h < 1000 ft AGL, h in feet, W20 = wind speed at 20 ft):

    sigma_w = 0.1 W20
    sigma_u = sigma_v = sigma_w / (0.177 + 0.000823 h)^0.4
    L_w = h
    L_u = L_v = h / (0.177 + 0.000823 h)^1.2

with W20 = 15 / 30 / 45 kt for light / moderate / severe turbulence.

Choices made here:

* Above 1000 ft AGL the 1000-ft values are held: sigma_u = sigma_v = sigma_w
  and L_u = L_v = L_w = 1000 ft (304.8 m). This is continuous at 1000 ft and
  isotropic there; the medium/high-altitude model (L = 1750 ft,
  probability-of-exceedance intensities) is NOT implemented.
* Below 10 ft AGL the 10-ft values are held, so L_w never reaches zero.
* u is along the mean wind, v lateral, w vertical (see `turbulence_field`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from types import MappingProxyType
from typing import Literal

from . import _checks

__all__ = [
    'DRYDEN_HEIGHT_MAX_M',
    'DRYDEN_HEIGHT_MIN_M',
    'DrydenScales',
    'DrydenTurbulence',
    'TURBULENCE_LEVELS',
    'TurbulenceLevel',
    'dryden_scales',
    'w20_mps',
]

TurbulenceLevel = Literal['none', 'light', 'moderate', 'severe']
TURBULENCE_LEVELS: tuple[str, ...] = ('none', 'light', 'moderate', 'severe')

FT_M = 0.3048                      # one foot [m]
KT_MPS = 1852.0 / 3600.0           # one knot [m/s]
DRYDEN_HEIGHT_MIN_M = 10.0 * FT_M   # heights below are clamped here [m]
DRYDEN_HEIGHT_MAX_M = 1000.0 * FT_M  # heights above are clamped here [m]
_W20_KT = MappingProxyType({'none': 0.0, 'light': 15.0, 'moderate': 30.0, 'severe': 45.0})

# Largest turbulence record a field may hold (samples per component and level).
MAX_SAMPLES = 2_000_000


@dataclass(frozen=True, slots=True)
class DrydenTurbulence:
    """Dryden turbulence settings (MIL-F-8785C low altitude).

    Attributes:
        level: 'none', 'light', 'moderate' or 'severe'.
        airspeed_mps: nominal airspeed of the vehicle [m/s], > 0. The spatial
            scales L are turned into time constants L / airspeed_mps (the
            vehicle is assumed to fly through a frozen field at this speed).
        duration_s: length of the turbulence record [s], > 0; the wind field
            refuses queries after it.
        sample_period_s: time step of the record [s], > 0 and <= duration_s;
            values between samples are interpolated linearly.
    """

    level: TurbulenceLevel
    airspeed_mps: float
    duration_s: float
    sample_period_s: float = 0.05

    def __post_init__(self) -> None:
        if self.level not in TURBULENCE_LEVELS:
            raise ValueError(
                f'DrydenTurbulence.level must be one of {TURBULENCE_LEVELS}, got {self.level!r}')
        _checks.positive('DrydenTurbulence', 'airspeed_mps', self.airspeed_mps)
        duration = _checks.positive('DrydenTurbulence', 'duration_s', self.duration_s)
        period = _checks.positive('DrydenTurbulence', 'sample_period_s', self.sample_period_s)
        if period > duration:
            raise ValueError(
                f'DrydenTurbulence.sample_period_s ({period!r}) must be <= '
                f'duration_s ({duration!r})')
        if duration / period > MAX_SAMPLES:
            raise ValueError(
                f'DrydenTurbulence.duration_s / sample_period_s = {duration / period:.3g} '
                f'samples exceeds the limit {MAX_SAMPLES}; shorten duration_s or '
                f'lengthen sample_period_s')


@dataclass(frozen=True, slots=True)
class DrydenScales:
    """Turbulence intensities [m/s] and scale lengths [m] at one height.

    u along the mean wind, v lateral, w vertical.
    """

    sigma_u_mps: float
    sigma_v_mps: float
    sigma_w_mps: float
    length_u_m: float
    length_v_m: float
    length_w_m: float


def w20_mps(level: TurbulenceLevel) -> float:
    """Wind speed at 20 ft [m/s] that sets the intensity of a turbulence level."""
    try:
        return _W20_KT[level] * KT_MPS
    except KeyError:
        raise ValueError(
            f'turbulence level must be one of {TURBULENCE_LEVELS}, got {level!r}') from None


def dryden_scales(level: TurbulenceLevel, height_agl_m: float) -> DrydenScales:
    """MIL-F-8785C low-altitude Dryden intensities and scales at a height AGL.

    Args:
        level: turbulence level; 'none' gives zero intensities.
        height_agl_m: height above ground level [m]; clamped to
            [10 ft, 1000 ft] = [3.048, 304.8] m.
    """
    sigma_w = 0.1 * w20_mps(level)
    h_m = float(height_agl_m)
    if math.isnan(h_m):
        raise ValueError('height_agl_m is NaN')
    h_m = min(max(h_m, DRYDEN_HEIGHT_MIN_M), DRYDEN_HEIGHT_MAX_M)
    h_ft = h_m / FT_M
    base = 0.177 + 0.000823 * h_ft
    sigma_uv = sigma_w / base ** 0.4
    length_uv = h_m / base ** 1.2
    return DrydenScales(
        sigma_u_mps=sigma_uv, sigma_v_mps=sigma_uv, sigma_w_mps=sigma_w,
        length_u_m=length_uv, length_v_m=length_uv, length_w_m=h_m)
