"""Input checks shared by the control modules (private).

Each helper raises ``ValueError`` whose message names the function and the input, so a
bad value is refused where it enters instead of becoming a NaN in a line command.
"""
from __future__ import annotations

import math
from numbers import Real


def finite(owner: str, name: str, value: object) -> float:
    """`value` as a float, or ValueError naming `owner` and `name` if it is not finite."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f'{owner}: {name} must be a real number, got {value!r}')
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f'{owner}: {name} must be finite, got {value!r}')
    return x


def time_step(owner: str, dt: object) -> float:
    """A finite, strictly positive time step [s]."""
    x = finite(owner, 'dt [s]', dt)
    if x <= 0.0:
        raise ValueError(f'{owner}: dt [s] must be > 0, got {dt!r}')
    return x


def is_finite_number(value: object) -> bool:
    """True for a real, finite number (bool excluded)."""
    return (not isinstance(value, bool) and isinstance(value, Real)
            and math.isfinite(float(value)))


def clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def wrap_pi(angle_rad: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi
