"""Input checks shared by the pure code: each failure is a ValueError naming the input.

``owner`` is the function or class that refuses the value and ``name`` the input; the
message reads ``owner: name must be ...`` (or ``Owner.field must be ...`` for the
parameter dataclasses, with ``sep='.'``), so a bad value is refused where it enters
instead of becoming a NaN later.
"""

from __future__ import annotations

import math
from numbers import Real


def finite(owner: str, name: str, value: object, sep: str = ': ') -> float:
    """`value` as a float, or ValueError if it is not a finite real number (bool refused)."""
    if type(value) is float and math.isfinite(value):     # the hot case, without the ABC check
        return value
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f'{owner}{sep}{name} must be a real number, got {value!r}')
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f'{owner}{sep}{name} must be finite, got {value!r}')
    return x


def non_negative(owner: str, name: str, value: object, sep: str = ': ') -> float:
    x = finite(owner, name, value, sep)
    if x < 0.0:
        raise ValueError(f'{owner}{sep}{name} must be >= 0, got {value!r}')
    return x


def positive(owner: str, name: str, value: object, sep: str = ': ') -> float:
    x = finite(owner, name, value, sep)
    if x <= 0.0:
        raise ValueError(f'{owner}{sep}{name} must be > 0, got {value!r}')
    return x


def time_step(owner: str, dt: object) -> float:
    """A finite, strictly positive time step [s]."""
    return positive(owner, 'dt [s]', dt)


def is_finite_number(value: object) -> bool:
    """True for a real, finite number (bool excluded)."""
    if type(value) is float:
        return math.isfinite(value)
    return (not isinstance(value, bool) and isinstance(value, Real)
            and math.isfinite(float(value)))


def clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def wrap_pi(angle_rad: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi
