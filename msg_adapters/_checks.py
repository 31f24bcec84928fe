"""Argument checks shared by the adapters: every failure is a ValueError naming the argument."""

from __future__ import annotations

import math

import numpy as np


def finite_float(name: str, value) -> float:
    """`value` as a Python float; ValueError naming `name` if it is not a finite real number."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be a real number, got {value!r}') from None
    if not math.isfinite(out):
        raise ValueError(f'{name} must be finite, got {out!r}')
    return out


def array(name: str, value, shape: tuple[int, ...] | None = None, *, finite: bool = True,
          trailing: tuple[int, ...] | None = None) -> np.ndarray:
    """`value` as a float64 array, checked against an exact `shape` or a `trailing` shape.

    With `trailing`, any number of leading (batch) axes is accepted, e.g. (3,) and (N, 3).
    """
    try:
        out = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'{name} must be an array of real numbers, got {value!r}') from None
    if shape is not None and out.shape != shape:
        raise ValueError(f'{name} must have shape {shape}, got {out.shape}')
    if trailing is not None and out.shape[out.ndim - len(trailing):] != trailing:
        raise ValueError(f'{name} must have shape (..., {", ".join(map(str, trailing))}), '
                         f'got {out.shape}')
    if finite and not np.all(np.isfinite(out)):
        raise ValueError(f'{name} must be finite, got {out!r}')
    return out


def covariance(name: str, value, n: int) -> np.ndarray:
    """An n x n covariance (or its row-major flat form), finite and symmetric to 1e-9 (relative)."""
    out = array(name, value)
    if out.shape == (n * n,):
        out = out.reshape(n, n)
    if out.shape != (n, n):
        raise ValueError(f'{name} must have shape ({n}, {n}) or ({n * n},), got {out.shape}')
    scale = max(1.0, float(np.max(np.abs(out))))
    if not np.allclose(out, out.T, rtol=0.0, atol=1e-9 * scale):
        raise ValueError(f'{name} must be symmetric')
    return out
