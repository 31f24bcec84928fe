"""International Standard Atmosphere (US Standard Atmosphere 1976), 0-20 km.

Two layers are modelled, which is all a parafoil drop needs:

* troposphere, geopotential altitude 0-11 km: temperature lapse -6.5 K/km;
* lower stratosphere, 11-20 km geopotential: isothermal at 216.65 K.

The inputs are *geometric* altitudes above mean sea level [m]; they are
converted to geopotential altitude with the 1976 effective Earth radius
r0 = 6356.766 km, H = r0 z / (r0 + z). The valid range is -500 m to
20 000 m geometric (the isothermal layer ends at 20 km geopotential, i.e.
20.063 km geometric, so the whole range stays inside the two layers).

Everything is a pure function of its argument; the scalar fast path
`isa_density_kgpm3` uses only ``math`` and allocates nothing.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    'ALTITUDE_MAX_M',
    'ALTITUDE_MIN_M',
    'Atmosphere',
    'AtmosphereRangeError',
    'isa',
    'isa_density_kgpm3',
    'pressure_altitude_m',
]

# Constants of the US Standard Atmosphere 1976 (immutable floats).
EARTH_RADIUS_M = 6_356_766.0          # effective radius for geopotential [m]
GAS_CONSTANT_JPKGK = 287.05287        # specific gas constant of dry air [J/(kg K)]
GAMMA = 1.4                           # ratio of specific heats [-]
G0_MPS2 = 9.80665                     # standard gravity [m/s^2]
SEA_LEVEL_TEMPERATURE_K = 288.15
SEA_LEVEL_PRESSURE_PA = 101_325.0
LAPSE_RATE_KPM = -0.0065              # troposphere dT/dH [K/m]
TROPOPAUSE_GEOPOTENTIAL_M = 11_000.0
TROPOPAUSE_TEMPERATURE_K = SEA_LEVEL_TEMPERATURE_K + LAPSE_RATE_KPM * TROPOPAUSE_GEOPOTENTIAL_M
ALTITUDE_MIN_M = -500.0               # valid geometric altitude range [m]
ALTITUDE_MAX_M = 20_000.0

_TROPO_EXPONENT = -G0_MPS2 / (LAPSE_RATE_KPM * GAS_CONSTANT_JPKGK)        # ~5.2559
_STRATO_SCALE_M = GAS_CONSTANT_JPKGK * TROPOPAUSE_TEMPERATURE_K / G0_MPS2  # ~6341.6 m
TROPOPAUSE_PRESSURE_PA = SEA_LEVEL_PRESSURE_PA * (
    TROPOPAUSE_TEMPERATURE_K / SEA_LEVEL_TEMPERATURE_K) ** _TROPO_EXPONENT


class AtmosphereRangeError(ValueError):
    """An altitude (or pressure) outside the modelled ISA range, or not finite."""


@dataclass(frozen=True, slots=True)
class Atmosphere:
    """Static air properties at one point.

    Attributes:
        density_kgpm3: air density [kg/m^3].
        pressure_pa: static pressure [Pa].
        temperature_k: static temperature [K].
        speed_of_sound_mps: speed of sound sqrt(gamma R T) [m/s].
    """

    density_kgpm3: float
    pressure_pa: float
    temperature_k: float
    speed_of_sound_mps: float


def _check_altitude(altitude_m: float) -> float:
    z = float(altitude_m)
    # The chained comparison is False for NaN, so NaN and +-inf land here too.
    if not ALTITUDE_MIN_M <= z <= ALTITUDE_MAX_M:
        raise AtmosphereRangeError(
            f'altitude_m={altitude_m!r} is outside the ISA model range '
            f'[{ALTITUDE_MIN_M:g}, {ALTITUDE_MAX_M:g}] m (geometric, above MSL)')
    return z


def _temperature_pressure(z_m: float) -> tuple[float, float]:
    """(temperature [K], pressure [Pa]) at a checked geometric altitude [m]."""
    h = EARTH_RADIUS_M * z_m / (EARTH_RADIUS_M + z_m)   # geopotential [m]
    if h <= TROPOPAUSE_GEOPOTENTIAL_M:
        t = SEA_LEVEL_TEMPERATURE_K + LAPSE_RATE_KPM * h
        p = SEA_LEVEL_PRESSURE_PA * (t / SEA_LEVEL_TEMPERATURE_K) ** _TROPO_EXPONENT
    else:
        t = TROPOPAUSE_TEMPERATURE_K
        p = TROPOPAUSE_PRESSURE_PA * math.exp(
            -(h - TROPOPAUSE_GEOPOTENTIAL_M) / _STRATO_SCALE_M)
    return t, p


def isa(altitude_m: float) -> Atmosphere:
    """ISA air properties at a geometric altitude above mean sea level.

    Args:
        altitude_m: geometric altitude above MSL [m], in [-500, 20000].

    Returns:
        Atmosphere with density [kg/m^3], pressure [Pa], temperature [K]
        and speed of sound [m/s].

    Raises:
        AtmosphereRangeError: altitude outside [-500, 20000] m, NaN or inf.
    """
    t, p = _temperature_pressure(_check_altitude(altitude_m))
    return Atmosphere(
        density_kgpm3=p / (GAS_CONSTANT_JPKGK * t),
        pressure_pa=p,
        temperature_k=t,
        speed_of_sound_mps=math.sqrt(GAMMA * GAS_CONSTANT_JPKGK * t),
    )


def isa_density_kgpm3(altitude_m: float) -> float:
    """ISA air density [kg/m^3] at a geometric altitude above MSL [m].

    Same model and range check as `isa` (identical numbers), without
    building an `Atmosphere`; meant for the integrator's inner loop.

    Raises:
        AtmosphereRangeError: altitude outside [-500, 20000] m, NaN or inf.
    """
    t, p = _temperature_pressure(_check_altitude(altitude_m))
    return p / (GAS_CONSTANT_JPKGK * t)


def pressure_altitude_m(pressure_pa: float) -> float:
    """Geometric altitude above MSL [m] at which the ISA static pressure is `pressure_pa`.

    The exact inverse of ``isa(h).pressure_pa`` (what a barometric altimeter
    set to 1013.25 hPa indicates, expressed as geometric altitude).

    Args:
        pressure_pa: static pressure [Pa].

    Raises:
        AtmosphereRangeError: pressure NaN/inf, or outside the ISA pressures of
            the altitude range [-500, 20000] m (about 107478 Pa to 5475 Pa).
    """
    p = float(pressure_pa)
    p_low = _temperature_pressure(ALTITUDE_MAX_M)[1]
    p_high = _temperature_pressure(ALTITUDE_MIN_M)[1]
    if not p_low <= p <= p_high:
        raise AtmosphereRangeError(
            f'pressure_pa={pressure_pa!r} is outside the ISA model range '
            f'[{p_low:.1f}, {p_high:.1f}] Pa, i.e. altitudes '
            f'[{ALTITUDE_MIN_M:g}, {ALTITUDE_MAX_M:g}] m (geometric, above MSL)')
    if p >= TROPOPAUSE_PRESSURE_PA:
        t = SEA_LEVEL_TEMPERATURE_K * (p / SEA_LEVEL_PRESSURE_PA) ** (1.0 / _TROPO_EXPONENT)
        h = (t - SEA_LEVEL_TEMPERATURE_K) / LAPSE_RATE_KPM
    else:
        h = TROPOPAUSE_GEOPOTENTIAL_M - _STRATO_SCALE_M * math.log(p / TROPOPAUSE_PRESSURE_PA)
    z = EARTH_RADIUS_M * h / (EARTH_RADIUS_M - h)
    # Round-off can push the end points a hair outside; stay in range.
    return min(max(z, ALTITUDE_MIN_M), ALTITUDE_MAX_M)
