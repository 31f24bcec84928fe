"""Input checks shared by the hardware emulators (private).

Each helper raises ``ValueError`` whose message names the function and the input, so a
bad value from the caller is refused where it enters instead of becoming a NaN later.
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


def non_negative(owner: str, name: str, value: object) -> float:
    x = finite(owner, name, value)
    if x < 0.0:
        raise ValueError(f'{owner}: {name} must be >= 0, got {value!r}')
    return x


def positive(owner: str, name: str, value: object) -> float:
    x = finite(owner, name, value)
    if x <= 0.0:
        raise ValueError(f'{owner}: {name} must be > 0, got {value!r}')
    return x


def time_step(owner: str, dt: object) -> float:
    return positive(owner, 'dt [s]', dt)
