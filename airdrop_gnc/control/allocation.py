"""Control allocation: symmetric and asymmetric brake to left/right steering-line pulls.

Convention (the dynamics model's, ``airdrop_sim.model.params``): brake inputs are
fractions of the full stroke, ``delta_s = (l + r) / 2 / stroke`` and
``delta_a = (r - l) / stroke`` (positive: right brake, right turn).  The exact inverse
is ``l = stroke * (delta_s - delta_a / 2)``, ``r = stroke * (delta_s + delta_a / 2)``.

Feasible set.  Each pull lies in [0, full_stroke_m], so a pair (delta_s, delta_a) is
reachable only when ``|delta_a| / 2 <= min(delta_s, 1 - delta_s)``; with no symmetric
brake (delta_s = 0), any turn needs some: a one-sided pull of the inner line has
``delta_s = |delta_a| / 2``.  Out of the set the allocator gives up one of the two:

* ``priority='turn'`` (default, all phases but flare): keep delta_a (clipped to
  [-1, 1]) and move delta_s the least, to ``clip(delta_s, |delta_a|/2, 1 - |delta_a|/2)``.
  Steering authority is what holds the track; the symmetric brake mostly trades speed.
  Example: delta_s 0, delta_a 0.4 -> l 0, r 0.52 m (stroke 1.30 m).
* ``priority='symmetric'`` (flare, abort): keep delta_s (clipped to [0, 1]) and shrink
  |delta_a| to ``2 min(delta_s, 1 - delta_s)``.  At full flare there is no turn left,
  which is the point of a flare: wings level, maximum brake.
  Example: delta_s 0.9, delta_a 0.4 -> l 1.04 m, r 1.30 m.

Rate limit.  Both lines move towards their targets by a common fraction of the way,
chosen so the faster line moves ``max_line_rate_mps * dt``: the pair moves along the
straight line to the target, so the mix of symmetric and asymmetric brake changes
smoothly instead of one line arriving first.  ``dt`` is the time since the previous
call (0.25 s at 4 Hz).  The default 0.4 m/s is the winch emulator's speed governor
(``airdrop_sim.hardware.winch``): a full stroke in 3.25 s.

Out-of-range but finite inputs are clipped and flagged; NaN/inf inputs are refused
with a ``ValueError`` that names the input.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from airdrop_sim.params_io import spec, validate

from airdrop_sim import checks as _checks

__all__ = ['AllocationParams', 'AllocationState', 'LinePullCommand', 'PRIORITIES',
           'allocate_fractions', 'allocation_init', 'allocation_step', 'pull_fractions']

PRIORITIES = ('turn', 'symmetric')
_TOL = 1e-12


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class AllocationParams:
    """Stroke and line-rate limits (defaults: CIMSA P1, seed 001; winch emulator)."""

    full_stroke_m: float = _f(1.30, gt=0.0, le=5.0, doc='line travel, 0 to full brake')
    max_line_rate_mps: float = _f(0.4, gt=0.0, le=10.0, doc='per-line pull rate limit')

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True)
class AllocationState:
    """The line pulls last commanded [m]."""

    left_m: float = 0.0
    right_m: float = 0.0


@dataclass(frozen=True)
class LinePullCommand:
    """Left and right steering-line pulls [m] in [0, full_stroke_m], sent to the drive box.

    ``saturated`` is True when the request was not delivered as asked this call: out of
    the feasible stroke set (``stroke_limited``) or slowed by the rate limit
    (``rate_limited``).
    """

    left_m: float
    right_m: float
    saturated: bool
    stroke_limited: bool = False
    rate_limited: bool = False


def allocation_init(left_m: float = 0.0, right_m: float = 0.0) -> AllocationState:
    return AllocationState(float(left_m), float(right_m))


def pull_fractions(cmd: LinePullCommand, params: AllocationParams) -> tuple[float, float]:
    """(delta_s, delta_a) of a line command, fractions of the stroke."""
    s = params.full_stroke_m
    return (cmd.left_m + cmd.right_m) / 2.0 / s, (cmd.right_m - cmd.left_m) / s


def allocate_fractions(brake_sym: float, delta_a: float, priority: str = 'turn'
                       ) -> tuple[float, float, bool]:
    """The feasible (delta_s, delta_a) nearest the request under ``priority``.

    Returns (delta_s, delta_a, limited) with limited True if either was changed.
    """
    owner = 'allocate_fractions'
    ds_req = _checks.finite(owner, 'brake_sym', brake_sym)
    da_req = _checks.finite(owner, 'delta_a', delta_a)
    if priority not in PRIORITIES:
        raise ValueError(f'{owner}: priority must be one of {PRIORITIES}, got {priority!r}')
    ds = _checks.clip(ds_req, 0.0, 1.0)
    da = _checks.clip(da_req, -1.0, 1.0)
    if priority == 'turn':
        half = abs(da) / 2.0
        ds = _checks.clip(ds, half, 1.0 - half)
    else:
        room = 2.0 * min(ds, 1.0 - ds)
        da = _checks.clip(da, -room, room)
    limited = abs(ds - ds_req) > _TOL or abs(da - da_req) > _TOL
    return ds, da, limited


def allocation_step(state: AllocationState, brake_sym: float, delta_a: float,
                    params: AllocationParams, dt: float, priority: str = 'turn'
                    ) -> tuple[AllocationState, LinePullCommand]:
    """Line pulls for (brake_sym, delta_a), within the stroke and the rate limit.

    Args:
        state: the pulls last commanded.
        brake_sym: symmetric brake, fraction of the stroke (clipped to [0, 1]).
        delta_a: asymmetric brake right - left, fraction of the stroke (clipped to [-1, 1]).
        params: stroke and rate limit.
        dt: time since the previous call [s], > 0.
        priority: 'turn' or 'symmetric', which to keep when both cannot be had.

    Raises:
        ValueError naming the input if brake_sym, delta_a or dt is not finite, dt <= 0
        or priority is unknown.
    """
    owner = 'allocation_step'
    dt = _checks.time_step(owner, dt)
    ds, da, stroke_limited = allocate_fractions(brake_sym, delta_a, priority)
    stroke = params.full_stroke_m
    left_target = _checks.clip(stroke * (ds - da / 2.0), 0.0, stroke)
    right_target = _checks.clip(stroke * (ds + da / 2.0), 0.0, stroke)

    d_left = left_target - state.left_m
    d_right = right_target - state.right_m
    biggest = max(abs(d_left), abs(d_right))
    reach = params.max_line_rate_mps * dt
    rate_limited = biggest > reach * (1.0 + 1e-12)
    frac = reach / biggest if rate_limited else 1.0
    left = _checks.clip(state.left_m + frac * d_left, 0.0, stroke)
    right = _checks.clip(state.right_m + frac * d_right, 0.0, stroke)
    cmd = LinePullCommand(left, right, stroke_limited or rate_limited,
                          stroke_limited, rate_limited)
    return AllocationState(left, right), cmd
