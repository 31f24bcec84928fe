"""Validation helpers for the environment parameter dataclasses (private).

Each helper raises ``ValueError`` whose message starts with the owning
class and field name, e.g. ``SteadyWind.speed_mps must be ...``.
"""
from __future__ import annotations

import math
from numbers import Real


def finite(owner: str, field: str, value: object) -> float:
    """`value` as a float, or ValueError if it is not a finite real number."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f'{owner}.{field} must be a real number, got {value!r}')
    x = float(value)
    if not math.isfinite(x):
        raise ValueError(f'{owner}.{field} must be finite, got {value!r}')
    return x


def non_negative(owner: str, field: str, value: object) -> float:
    x = finite(owner, field, value)
    if x < 0.0:
        raise ValueError(f'{owner}.{field} must be >= 0, got {value!r}')
    return x


def positive(owner: str, field: str, value: object) -> float:
    x = finite(owner, field, value)
    if x <= 0.0:
        raise ValueError(f'{owner}.{field} must be > 0, got {value!r}')
    return x
