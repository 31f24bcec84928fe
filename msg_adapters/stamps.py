"""Time stamps: seconds [s] <-> builtin_interfaces/Time (sec: int32, nanosec: uint32 < 1e9)."""

from __future__ import annotations

import math
from decimal import ROUND_HALF_UP, Decimal

__all__ = ['seconds_to_stamp', 'stamp_to_seconds', 'nanoseconds_to_stamp', 'stamp_to_nanoseconds',
           'SEC_MAX']

SEC_MAX = 2 ** 31 - 1   #: largest `sec` a builtin_interfaces/Time holds (int32)


def seconds_to_stamp(t_s: float) -> tuple[int, int]:
    """(sec, nanosec) of a time [s] >= 0, rounded to the nearest nanosecond.

    The rounding is done in decimal on the value the float stands for (its shortest repr,
    the number the caller wrote), ties away from zero, so it does not suffer from
    ``t_s * 1e9`` rounding nor from the binary value of the float being a hair below a tie:
    1.5e-9 s -> (0, 2), 2.5e-9 s -> (0, 3), 0.4e-9 s -> (0, 0), 0.9999999996 s -> (1, 0).
    Negative, NaN, infinite and out-of-range (sec > 2**31 - 1) times raise ValueError
    naming ``t_s``.
    """
    try:
        t = float(t_s)
    except (TypeError, ValueError):
        raise ValueError(f't_s must be a real number, got {t_s!r}') from None
    if not math.isfinite(t):
        raise ValueError(f't_s must be finite, got {t!r}')
    if t < 0.0:
        raise ValueError(f't_s must be >= 0 (ROS stamps are not negative here), got {t!r}')
    ns = int((Decimal(repr(t)) * 1_000_000_000).to_integral_value(rounding=ROUND_HALF_UP))
    if ns // 1_000_000_000 > SEC_MAX:
        raise ValueError(f't_s must be below 2**31 s (int32 seconds of a ROS stamp), got {t!r}')
    return nanoseconds_to_stamp(ns)


def nanoseconds_to_stamp(t_ns: int) -> tuple[int, int]:
    """(sec, nanosec) of an integer time [ns] >= 0."""
    if isinstance(t_ns, bool) or not isinstance(t_ns, int):
        try:
            if int(t_ns) != t_ns:
                raise ValueError
            t_ns = int(t_ns)
        except (TypeError, ValueError, OverflowError):
            raise ValueError(f't_ns must be an integer, got {t_ns!r}') from None
    if t_ns < 0:
        raise ValueError(f't_ns must be >= 0, got {t_ns}')
    sec, nanosec = divmod(t_ns, 1_000_000_000)
    if sec > SEC_MAX:
        raise ValueError(f'time {t_ns} ns is beyond the int32 seconds of a ROS stamp')
    return sec, nanosec


def stamp_to_nanoseconds(sec: int, nanosec: int) -> int:
    """Integer time [ns] of a stamp."""
    return int(sec) * 1_000_000_000 + int(nanosec)


def stamp_to_seconds(sec: int, nanosec: int) -> float:
    """Time [s] of a stamp: the float nearest to sec + nanosec * 1e-9 (one rounding).

    `seconds_to_stamp` inverts it exactly for times below ~4e6 s (where a float still
    resolves half a nanosecond).
    """
    if not 0 <= int(nanosec) < 1_000_000_000:
        raise ValueError(f'nanosec must be in [0, 1e9), got {nanosec}')
    return stamp_to_nanoseconds(sec, nanosec) / 1_000_000_000
