"""Ground commands bridged by the radio emulator, and their validation.

Seed 002 section 4.3.2 step (7): the master controller "monitors the ground monitoring
software for new control commands.  If it monitors the valid ground instruction, it
runs the control algorithm according to the ground instruction ...; if there is no
valid ground instruction, it runs the pre-loaded control algorithm".  Table 1: the
communication radio emulator "bridges ground commands to airborne systems".  This
module says what "valid" means; ``master_controller`` applies the valid ones.

Kinds and the fields each needs (fields a kind does not use are ignored):

* ``new_target``: ``target_ne_m`` (north, east) [m] in the drop-zone NED frame.
* ``manual_turn``: ``turn_rate_radps`` (NED yaw rate, + right) and ``duration_s``.
* ``abort``: none.  ``resume_auto``: none.

A command is refused, with a reason that starts with a short keyword and names the
field, when it is: not a ``GroundCommand``; of an unknown kind; has a seq that is not a
non-negative integer; a non-finite ``sent_s``; future-dated (sent more than
``max_future_s`` after now: the sender's clock is ahead or the stamp is corrupt);
stale (older than ``max_age_s``); a duplicate or older seq than the last accepted one
(replays, reordered packets); missing a field its kind needs or has a non-finite one; a
target beyond ``mission_radius_m`` from the drop-zone origin; a turn rate beyond the
vehicle limit; a duration <= 0 or above ``max_duration_s``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from numbers import Integral

from airdrop_sim.params_io import spec, validate

from airdrop_sim import checks as _checks

__all__ = ['GROUND_KINDS', 'GroundCommand', 'GroundCommandLimits', 'validate_ground_command']

GROUND_KINDS = ('new_target', 'manual_turn', 'abort', 'resume_auto')


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class GroundCommand:
    """One command from the ground station, as the radio delivers it (not yet trusted).

    Attributes:
        kind: 'new_target', 'manual_turn', 'abort' or 'resume_auto'.
        sent_s: the sender's time stamp [s], same time base as the master's clock.
        seq: sequence number, increasing by the sender's command.
        target_ne_m: new target (north, east) [m], drop-zone NED frame (new_target).
        turn_rate_radps: turn-rate demand [rad/s], + right turn (manual_turn).
        duration_s: how long the manual turn lasts [s] (manual_turn).
    """

    kind: str
    sent_s: float
    seq: int
    target_ne_m: tuple[float, float] | None = None
    turn_rate_radps: float | None = None
    duration_s: float | None = None


@dataclass(frozen=True)
class GroundCommandLimits:
    """Acceptance limits for ground commands.

    * ``max_age_s`` 2.0: a command older than this is stale (eight 4 Hz control cycles).
    * ``max_future_s`` 0.1: tolerated clock offset for a stamp ahead of the master's clock.
    * ``mission_radius_m`` 20 km: targets farther from the drop-zone origin are refused.
    * ``turn_rate_limit_radps`` 0.14 (8 deg/s): the vehicle's turn-rate limit.
    * ``max_duration_s`` 120: the longest manual turn (a full circle at 3 deg/s).
    """

    max_age_s: float = _f(2.0, gt=0.0, le=60.0)
    max_future_s: float = _f(0.1, ge=0.0, le=10.0)
    mission_radius_m: float = _f(20000.0, gt=0.0, le=500000.0)
    turn_rate_limit_radps: float = _f(0.14, gt=0.0, le=5.0)
    max_duration_s: float = _f(120.0, gt=0.0, le=3600.0)

    def __post_init__(self) -> None:
        validate(self)


def _fmt(value: object) -> str:
    if isinstance(value, float):
        return f'{value:g}'
    if isinstance(value, (tuple, list)):
        return '(' + ', '.join(_fmt(v) for v in value) + ')'
    return repr(value)


def _number_field(name: str, value: object, kind: str) -> tuple[float | None, str]:
    if value is None:
        return None, f'missing field: {name} is required for {kind}'
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None, f'malformed field: {name} must be a number, got {value!r}'
    if not math.isfinite(float(value)):
        return None, f'not finite: {name} is {_fmt(float(value))}'
    return float(value), ''


def validate_ground_command(cmd: object, now_s: float, last_seq: int | None,
                            limits: GroundCommandLimits) -> tuple[bool, str]:
    """Whether ``cmd`` may be obeyed at ``now_s``, and why not.

    Args:
        cmd: the received command.
        now_s: the master's clock [s].
        last_seq: seq of the last accepted command, or None if none yet.
        limits: acceptance limits.

    Returns:
        (True, 'accepted') or (False, reason); the reason starts with a keyword
        ('stale', 'future-dated', 'duplicate seq', 'old seq', 'unknown kind',
        'bad seq', 'missing field', 'malformed field', 'not finite', 'target too far',
        'turn too fast', 'bad duration') and names the field.

    Raises:
        ValueError if now_s is not finite (a caller error, not a bad command).
    """
    now = _checks.finite('validate_ground_command', 'now_s', now_s)
    if not isinstance(cmd, GroundCommand):
        return False, f'malformed command: expected a GroundCommand, got {type(cmd).__name__}'
    if cmd.kind not in GROUND_KINDS:
        return False, (f'unknown kind: kind {cmd.kind!r} is not one of '
                       f'{", ".join(GROUND_KINDS)}')
    if isinstance(cmd.seq, bool) or not isinstance(cmd.seq, Integral) or cmd.seq < 0:
        return False, f'bad seq: seq must be a non-negative integer, got {cmd.seq!r}'
    if not _checks.is_finite_number(cmd.sent_s):
        return False, f'not finite: sent_s is {cmd.sent_s!r}'

    sent = float(cmd.sent_s)
    age = now - sent
    if -age > limits.max_future_s:
        return False, (f'future-dated: sent_s {sent:.2f} s is {-age:.2f} s ahead of now '
                       f'{now:.2f} s (max_future_s {limits.max_future_s:.2f} s)')
    if age > limits.max_age_s:
        return False, (f'stale: sent_s {sent:.2f} s, age {age:.2f} s > max_age_s '
                       f'{limits.max_age_s:.2f} s')
    if last_seq is not None:
        if cmd.seq == last_seq:
            return False, f'duplicate seq: seq {cmd.seq} was already accepted'
        if cmd.seq < last_seq:
            return False, f'old seq: seq {cmd.seq} < last accepted seq {last_seq}'

    if cmd.kind == 'new_target':
        return _check_target(cmd.target_ne_m, limits)
    if cmd.kind == 'manual_turn':
        rate, why = _number_field('turn_rate_radps', cmd.turn_rate_radps, cmd.kind)
        if why:
            return False, why
        if abs(rate) > limits.turn_rate_limit_radps:
            return False, (f'turn too fast: turn_rate_radps {rate:.3f} exceeds the vehicle '
                           f'limit {limits.turn_rate_limit_radps:.3f} rad/s')
        duration, why = _number_field('duration_s', cmd.duration_s, cmd.kind)
        if why:
            return False, why
        if duration <= 0.0:
            return False, f'bad duration: duration_s {duration:g} must be > 0'
        if duration > limits.max_duration_s:
            return False, (f'bad duration: duration_s {duration:g} s exceeds max_duration_s '
                           f'{limits.max_duration_s:g} s')
    return True, 'accepted'


def _check_target(target: object, limits: GroundCommandLimits) -> tuple[bool, str]:
    if target is None:
        return False, 'missing field: target_ne_m is required for new_target'
    if not isinstance(target, (tuple, list)) or len(target) != 2:
        return False, f'malformed field: target_ne_m must be (north, east), got {target!r}'
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in target):
        return False, f'malformed field: target_ne_m must hold numbers, got {target!r}'
    north, east = float(target[0]), float(target[1])
    if not (math.isfinite(north) and math.isfinite(east)):
        return False, f'not finite: target_ne_m is {_fmt((north, east))}'
    distance = math.hypot(north, east)
    if distance > limits.mission_radius_m:
        return False, (f'target too far: target_ne_m {_fmt((north, east))} is '
                       f'{distance:.0f} m from the drop-zone origin (mission_radius_m '
                       f'{limits.mission_radius_m:.0f} m)')
    return True, 'accepted'
