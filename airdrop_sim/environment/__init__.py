"""Environment models as pure functions: ISA atmosphere and wind (steady, shear,
Dryden turbulence, discrete gusts).

Positions are in the drop-zone NED frame [m]: height AGL = -z, MSL altitude =
ground_altitude_m - z. Everything here is immutable once built; nothing loads
files or keeps state at import.
"""
from .atmosphere import (
    Atmosphere, AtmosphereRangeError, isa, isa_density_kgpm3, pressure_altitude_m)
from .dryden import (
    DrydenScales, DrydenTurbulence, TURBULENCE_LEVELS, TurbulenceLevel, dryden_scales, w20_mps)
from .gusts import DiscreteGust, gust_velocity_ned_mps
from .heights import altitude_msl_m, height_agl_m
from .mean_wind import (
    ShearProfile, SteadyWind, shear_factor, shear_factor_many, steady_wind_ne_mps)
from .turbulence_field import TURBULENCE_HEIGHTS_M, TurbulenceField, make_turbulence_field
from .wind import WindField, WindParams, make_wind_field

__all__ = [
    'Atmosphere',
    'AtmosphereRangeError',
    'DiscreteGust',
    'DrydenScales',
    'DrydenTurbulence',
    'ShearProfile',
    'SteadyWind',
    'TURBULENCE_HEIGHTS_M',
    'TURBULENCE_LEVELS',
    'TurbulenceField',
    'TurbulenceLevel',
    'WindField',
    'WindParams',
    'altitude_msl_m',
    'dryden_scales',
    'gust_velocity_ned_mps',
    'height_agl_m',
    'isa',
    'isa_density_kgpm3',
    'make_turbulence_field',
    'make_wind_field',
    'pressure_altitude_m',
    'shear_factor',
    'shear_factor_many',
    'steady_wind_ne_mps',
    'w20_mps',
]
