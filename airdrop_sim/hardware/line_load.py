"""Load simulator: the steering-line tension that the dynamics put on one winch.

Seed 002 section 4.3.2 step (4): "the load simulator sends the simulated load control
quantity to the load actuator to apply the simulated load to the maneuvering line".
This module computes that quantity: the tension [N] in one side's steering (brake)
line, from the canopy dynamic pressure and that side's trailing-edge deflection,

    T = q_bar * S * (c_tension_0 + c_tension_per_deflection * deflection_fraction),

with ``deflection_fraction`` = line pull / full stroke in [0, 1].

This is an ENGINEERING MODEL, not a measured or published law.  It treats the brake
lines as carrying the hinge load of a trailing-edge flap, linear in deflection.  How
the default coefficients were chosen (an order-of-magnitude estimate, to be replaced by
load-cell data when there is some):

* Braked flap: the brake lines of one side fan out over roughly half the span and pull
  down the aft ~15 % of the chord, so the flap of one side has area
  ``S_flap ~ 0.15 * S / 2 = 0.075 S``.
* Hinge moment balance with the lines leaving the trailing edge roughly normal to the
  flap: ``T * c_flap ~ dCp * q_bar * S_flap * c_flap / 2``, so
  ``T / (q_bar S) ~ 0.0375 dCp``.
* Net pressure difference across the flap: ``dCp ~ 0.3`` undeflected (the aft loading
  of a cambered ram-air section, a line "trim" load) rising to ``dCp ~ 0.8`` at full
  stroke.  That gives ``c_tension_0 = 0.0375 * 0.3 ~ 0.011`` and
  ``c_tension_0 + c_tension_per_deflection = 0.0375 * 0.8 ~ 0.030``, so
  ``c_tension_per_deflection ~ 0.018``.

For a 90 m^2 canopy at q_bar = 150 Pa (q_bar S = 13.5 kN) the defaults give 148.5 N per
side undeflected, 270 N at half stroke and 391.5 N at full stroke.  As a cross-check,
150 Pa is the dynamic pressure of the CIMSA P1 flight test (seed_tables ``cimsa_p1``:
14.5 m/s horizontal, 5.6 m/s down, V = 15.5 m/s, sea level: 0.5 * 1.225 * 15.5^2 =
148 Pa), where the 600 kg payload gives ~5.9 kN of total canopy force; 390 N per side at
full brake is ~7 % of it, 13 % for both sides.

The model has no stall break above full stroke (the stroke ends there) and no line
dynamics (stretch, flutter); a line cannot push, so the tension is never negative.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from airdrop_sim.params_io import spec, validate

__all__ = ['LineLoadParams', 'line_tension_n']


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class LineLoadParams:
    """Coefficients of the steering-line tension model (see the module docstring).

    Attributes:
        c_tension_0: tension per side at zero deflection over q_bar * S [-].
        c_tension_per_deflection: extra tension per side per unit deflection fraction,
            over q_bar * S [-] (full stroke = 1).
    """

    c_tension_0: float = _f(0.011, ge=0.0, le=0.2,
                            doc='T / (q_bar S) per side at zero deflection')
    c_tension_per_deflection: float = _f(0.018, ge=0.0, le=0.5,
                                         doc='dT / d(deflection fraction) / (q_bar S)')

    def __post_init__(self) -> None:
        validate(self)


def line_tension_n(q_bar_pa, canopy_area_m2, deflection_fraction, params: LineLoadParams):
    """Tension in one side's steering line [N].

    Args:
        q_bar_pa: canopy dynamic pressure [Pa], finite and >= 0 (scalar or array).
        canopy_area_m2: canopy reference area [m^2], finite and > 0.
        deflection_fraction: that side's line pull / full stroke [-], in [0, 1]
            (scalar or array, broadcast against ``q_bar_pa``).
        params: the model coefficients.

    Returns:
        Tension [N], >= 0: a float for scalar inputs, else an array.

    Raises:
        ValueError: an input is not finite or is out of its range (the message names it).
    """
    if isinstance(q_bar_pa, float) and isinstance(canopy_area_m2, float) \
            and isinstance(deflection_fraction, float):
        # scalar fast path (called every winch substep); NaN fails every comparison
        if not (0.0 <= q_bar_pa < math.inf):
            raise ValueError(f'line_tension_n: q_bar_pa must be finite and >= 0, '
                             f'got {q_bar_pa!r}')
        if not (0.0 < canopy_area_m2 < math.inf):
            raise ValueError(f'line_tension_n: canopy_area_m2 must be finite and > 0, '
                             f'got {canopy_area_m2!r}')
        if not (0.0 <= deflection_fraction <= 1.0):
            raise ValueError('line_tension_n: deflection_fraction must be finite and in '
                             f'[0, 1], got {deflection_fraction!r}')
        return q_bar_pa * canopy_area_m2 * (params.c_tension_0
                                            + params.c_tension_per_deflection
                                            * deflection_fraction)
    q = np.asarray(q_bar_pa, dtype=float)
    area = np.asarray(canopy_area_m2, dtype=float)
    frac = np.asarray(deflection_fraction, dtype=float)
    if not np.all(np.isfinite(q)) or np.any(q < 0.0):
        raise ValueError(f'line_tension_n: q_bar_pa must be finite and >= 0, got {q_bar_pa!r}')
    if not np.all(np.isfinite(area)) or np.any(area <= 0.0):
        raise ValueError(
            f'line_tension_n: canopy_area_m2 must be finite and > 0, got {canopy_area_m2!r}')
    if not np.all(np.isfinite(frac)) or np.any(frac < 0.0) or np.any(frac > 1.0):
        raise ValueError('line_tension_n: deflection_fraction must be finite and in [0, 1], '
                         f'got {deflection_fraction!r}')
    tension = q * area * (params.c_tension_0 + params.c_tension_per_deflection * frac)
    tension = np.maximum(tension, 0.0)
    return float(tension) if tension.ndim == 0 else tension
