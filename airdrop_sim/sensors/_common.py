"""Machinery shared by the sensor models: sample schedule, latency queue, noise processes.

Every sensor follows one pattern. Its state (a frozen dataclass) holds the error states
(biases, correlated errors) and a `Schedule`:

* the sensor samples at the epochs t0_s + k / rate_hz, k = 0, 1, 2, ...; it is *due*
  at the first loop step whose time reaches the next epoch, and samples the truth of
  that step (if the loop step divides the sensor period, that is the epoch itself);
* a sample is queued with deliver_at_s = epoch + latency_s and handed out at the first
  loop step whose time reaches deliver_at_s;
* times within `TIME_TOLERANCE_PERIODS` of a period of each other count as equal, so a
  loop that accumulates ``t += dt`` (and so drifts by round-off) keeps exact counts.

If the loop step is coarser than the sensor period, the sensor samples once per loop
step (the missed epochs are skipped, not delivered in a burst) and its error processes
are propagated over the time actually elapsed, so their statistics stay right.

Nothing here keeps state between calls: functions take a schedule and return a new one.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from airdrop_sim.params_io import spec

__all__ = [
    'TIME_TOLERANCE_PERIODS',
    'Schedule',
    'digitise',
    'enqueue',
    'gauss_markov_step',
    'is_due',
    'mark_sampled',
    'new_schedule',
    'param',
    'frozen_array',
    'release',
]

TIME_TOLERANCE_PERIODS = 1e-6   # times closer than this fraction of a period are equal


def param(default: Any, **constraints) -> Any:
    """A parameter field with a default and ``params_io.spec`` constraints."""
    return field(default=default, metadata=spec(**constraints))


def frozen_array(values) -> np.ndarray:
    """A float copy of ``values`` that cannot be written to (samples and states are values)."""
    out = np.array(values, dtype=float)
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class Schedule:
    """When a sensor samples next and what it has measured but not yet delivered.

    Attributes:
        t0_s: start time of the sensor; epochs are t0_s + k / rate_hz [s].
        next_index: k of the next epoch.
        last_epoch_s: time of the last sample taken (t0_s before the first) [s];
            error processes are propagated from here.
        pending: (deliver_at_s, sample) pairs in delivery order.
    """

    t0_s: float
    next_index: int = 0
    last_epoch_s: float = 0.0
    pending: tuple[tuple[float, Any], ...] = ()

    def next_epoch_s(self, rate_hz: float) -> float:
        """Time of the next epoch [s]."""
        return self.t0_s + self.next_index / rate_hz


def new_schedule(t0_s: float) -> Schedule:
    t0_s = float(t0_s)
    if not math.isfinite(t0_s):
        raise ValueError(f't0_s must be finite, got {t0_s!r}')
    return Schedule(t0_s=t0_s, next_index=0, last_epoch_s=t0_s, pending=())


def is_due(schedule: Schedule, t_s: float, rate_hz: float) -> bool:
    """True if a loop step at ``t_s`` has reached the next epoch."""
    return (t_s - schedule.t0_s) * rate_hz >= schedule.next_index - TIME_TOLERANCE_PERIODS


def mark_sampled(schedule: Schedule, t_s: float, rate_hz: float) -> Schedule:
    """The schedule after taking a sample at ``t_s``: the next epoch lies after ``t_s``."""
    reached = math.floor((t_s - schedule.t0_s) * rate_hz + TIME_TOLERANCE_PERIODS)
    return Schedule(schedule.t0_s, max(schedule.next_index + 1, reached + 1), t_s,
                    schedule.pending)


def enqueue(schedule: Schedule, deliver_at_s: float, sample: Any) -> Schedule:
    """Queue ``sample`` for delivery at ``deliver_at_s`` (kept in delivery order)."""
    pending = schedule.pending + ((deliver_at_s, sample),)
    if len(pending) > 1 and pending[-2][0] > deliver_at_s:
        pending = tuple(sorted(pending, key=lambda item: item[0]))
    return Schedule(schedule.t0_s, schedule.next_index, schedule.last_epoch_s, pending)


def release(schedule: Schedule, t_s: float, rate_hz: float) -> tuple[Schedule, list]:
    """Split off the samples due for delivery at a loop step at ``t_s``."""
    if not schedule.pending:
        return schedule, []
    limit = t_s + TIME_TOLERANCE_PERIODS / rate_hz
    n = 0
    while n < len(schedule.pending) and schedule.pending[n][0] <= limit:
        n += 1
    if n == 0:
        return schedule, []
    out = [sample for _, sample in schedule.pending[:n]]
    return (Schedule(schedule.t0_s, schedule.next_index, schedule.last_epoch_s,
                     schedule.pending[n:]), out)


def digitise(values: np.ndarray, step: float, limit: float) -> np.ndarray:
    """Round to a multiple of ``step`` (0: no rounding), then clip to +-``limit``.

    Clipping last keeps a saturated output exactly at the full-scale value.
    """
    # rint and minimum(maximum()) are what round and clip do, without their dispatch
    if step > 0.0:
        values = np.rint(values / step) * step
    return np.minimum(np.maximum(values, -limit), limit)


def gauss_markov_step(x: np.ndarray, sigma: np.ndarray, time_constant_s: float,
                      dt_s: float, noise: np.ndarray) -> np.ndarray:
    """Exact discrete step of a first-order Gauss-Markov process.

    dx/dt = -x / tau + w, stationary standard deviation ``sigma``:
    x[k+1] = phi x[k] + sigma sqrt(1 - phi^2) n,  phi = exp(-dt / tau),  n ~ N(0, 1),
    so the autocorrelation is exp(-|lag| / tau) whatever the sample interval.
    """
    phi = math.exp(-dt_s / time_constant_s)
    return phi * x + sigma * math.sqrt(max(0.0, 1.0 - phi * phi)) * noise
