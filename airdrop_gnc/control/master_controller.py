"""The master control computer: mission, arbitration, 4 Hz control quantity.

Seed 002 section 4.3.1 (3): the master controller holds the mission injected before
release (target, hovering point, navigation and control mode, hovering radius, glide
ratio).  Section 4.3.2 (7): it "monitors the ground monitoring software for new control
commands.  If it monitors the valid ground instruction, it runs the control algorithm
according to the ground instruction, calculates the control quantity, and sends it to
the motor drive control box; if there is no valid ground instruction, it runs the
pre-loaded control algorithm".  Section 5: "the control quantity ... is generated at a
frequency of 4 Hz".

Contract: ``master_step(state, t_s, guidance_cmd, nav, ground_cmds, params, dt)`` is a
pure function.  The guidance is not called from here: the caller passes the
``GuidanceCommand`` it produced this cycle (flown with the current ``state.mission``,
which the output also carries), so the master is tested with hand-made commands.

Each call (any rate, e.g. the 100 Hz simulation step):

1. An expired manual turn ends (back to guidance).
2. Ground commands are checked in order with ``validate_ground_command``; refused ones
   are logged and reported, and guidance keeps flying.  Accepted ones act at once:

   * ``new_target``: replaces the mission target; the loiter (hovering) point moves
     with it if it was the target.  The guidance flies to it from its next cycle.
   * ``manual_turn``: the ground turn rate replaces the guidance turn demand for
     ``duration_s`` from receipt; the symmetric brake stays the guidance's.
   * ``abort``: latched until ``resume_auto``: wings level (turn demand 0), symmetric
     brake ``abort_brake_sym`` (default 1.0, the flare setting: slowest forward speed,
     so the load comes down near the abort point) with symmetric priority, and a
     cluster release request if ``abort_releases_cluster``.
   * ``resume_auto``: ends a manual turn or an abort.

   The latest accepted override wins (a manual turn after an abort replaces it); a new
   target does not end an override.  A cluster release, once requested by guidance or
   abort, stays requested: the hardware cannot undo it.
3. A valid guidance command whose phase differs from the last one is logged as a
   ``PhaseChange`` at the command's time.
4. At most one control output per ``1 / control_rate_hz``, on the grid
   ``t0_s + k / control_rate_hz`` (missed ticks are skipped, not bunched).  Between
   ticks ``line_pull`` is None.  At a tick the turn demand (clipped to the vehicle
   limit ``turn.turn_rate_limit_radps``) and the symmetric brake (clipped to [0, 1])
   go through the turn-rate controller and the allocator (symmetric priority in the
   flare phase and in an abort, turn priority otherwise); the controller integrates
   over the time since the previous output.  A guidance command that is missing,
   non-finite anywhere, of unknown phase or stale makes the master hold the previous
   line pulls and report it, unless an override does not need it (abort; a manual
   turn takes the last valid brake).  Without a usable navigation yaw rate the turn
   controller runs feed-forward only.

``mission.control_mode`` is carried but does not gate ground commands: the seed's
step (7) obeys any valid ground instruction.
"""
from __future__ import annotations

import functools

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from airdrop_gnc.guidance.command import PHASES, GuidanceCommand, PhaseChange
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.navigation.estimate import NavEstimate
from airdrop_sim.params_io import ParameterError, from_mapping, spec, validate

from airdrop_sim import checks as _checks
from .allocation import (AllocationParams, AllocationState, LinePullCommand,
                         allocation_init, allocation_step)
from .ground_command import GroundCommand, GroundCommandLimits, validate_ground_command
from .turn_controller import (TurnControllerParams, TurnControllerState, turn_init,
                              turn_step, yaw_rate_ned_radps)

__all__ = ['MasterParams', 'MasterState', 'MasterOutput', 'MasterCounters',
           'RefusedCommand', 'check_mission', 'master_init', 'master_step']

_TICK_TOL_S = 1e-9
_CLOCK_TOL_S = 1e-6


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class MasterParams:
    """Master controller parameters.

    * ``control_rate_hz`` 4.0: the seed's control-quantity rate (also JPADS, notes-gnc 4).
    * ``max_command_age_s`` 2.0, ``max_command_future_s`` 0.1, ``mission_radius_m``
      20 km, ``max_manual_duration_s`` 120: ground-command acceptance
      (``GroundCommandLimits``); the turn-rate limit is ``turn.turn_rate_limit_radps``.
    * ``max_guidance_age_s`` 2.0: an older guidance command counts as missing.
    * ``nominal_airspeed_mps`` 14.5 (CIMSA P1 flight test, seed 001) and
      ``loiter_turn_fraction`` 0.8: a mission's loiter radius must be at least
      V / (0.8 * turn-rate limit) = 129 m with the defaults, so the loiter circle
      leaves 20 % of the turn authority for wind.
    * ``abort_brake_sym`` 1.0 and ``abort_releases_cluster`` True: see the module doc.
    * ``max_log_entries`` 1000: the refused-command and phase logs keep the latest
      entries (the counters keep totals).
    """

    control_rate_hz: float = _f(4.0, gt=0.0, le=100.0)
    max_command_age_s: float = _f(2.0, gt=0.0, le=60.0)
    max_command_future_s: float = _f(0.1, ge=0.0, le=10.0)
    mission_radius_m: float = _f(20000.0, gt=0.0, le=500000.0)
    max_manual_duration_s: float = _f(120.0, gt=0.0, le=3600.0)
    max_guidance_age_s: float = _f(2.0, gt=0.0, le=60.0)
    nominal_airspeed_mps: float = _f(14.5, gt=0.0, le=100.0)
    loiter_turn_fraction: float = _f(0.8, gt=0.0, le=1.0)
    abort_brake_sym: float = _f(1.0, ge=0.0, le=1.0)
    abort_releases_cluster: bool = _f(True)
    max_log_entries: int = _f(1000, ge=1, le=1000000)
    turn: TurnControllerParams = field(default_factory=TurnControllerParams,
                                       metadata=spec())
    allocation: AllocationParams = field(default_factory=AllocationParams,
                                         metadata=spec())

    def __post_init__(self) -> None:
        validate(self)

    @property
    def control_period_s(self) -> float:
        return 1.0 / self.control_rate_hz

    @property
    def turn_rate_limit_radps(self) -> float:
        """The vehicle's turn-rate limit [rad/s], applied to every demand."""
        return self.turn.turn_rate_limit_radps

    @property
    def ground_limits(self) -> GroundCommandLimits:
        return _ground_limits(self)

    def _build_ground_limits(self) -> GroundCommandLimits:
        return GroundCommandLimits(
            max_age_s=self.max_command_age_s, max_future_s=self.max_command_future_s,
            mission_radius_m=self.mission_radius_m,
            turn_rate_limit_radps=self.turn_rate_limit_radps,
            max_duration_s=self.max_manual_duration_s)

    @property
    def min_loiter_radius_m(self) -> float:
        return self.nominal_airspeed_mps / (self.loiter_turn_fraction
                                            * self.turn_rate_limit_radps)


@dataclass(frozen=True)
class RefusedCommand:
    t_s: float
    seq: object
    kind: object
    reason: str


@dataclass(frozen=True)
class MasterCounters:
    outputs: int = 0
    held_outputs: int = 0
    ground_accepted: int = 0
    ground_refused: int = 0
    guidance_faults: int = 0


@dataclass(frozen=True)
class MasterState:
    """Everything the master controller remembers between calls.

    ``override`` is 'none', 'manual_turn' or 'abort'; a manual turn ends at
    ``override_until_s``.  ``next_tick`` is the index k of the next output time
    ``t0_s + k / control_rate_hz``.
    """

    mission: Mission
    t0_s: float
    t_last_s: float | None = None
    next_tick: int = 0
    last_tick_s: float | None = None
    phase: str | None = None
    phase_log: tuple[PhaseChange, ...] = ()
    override: str = 'none'
    override_turn_rate_radps: float | None = None
    override_until_s: float | None = None
    override_seq: int | None = None
    last_seq: int | None = None
    refused: tuple[RefusedCommand, ...] = ()
    counters: MasterCounters = MasterCounters()
    turn: TurnControllerState = TurnControllerState()
    allocation: AllocationState = AllocationState()
    last_line_pull: LinePullCommand | None = None
    last_brake_sym: float = 0.0
    yaw_rate_filtered_radps: float | None = None
    release_requested: bool = False
    nav_fault: bool = False
    clipping: bool = False


@dataclass(frozen=True)
class MasterOutput:
    """What one call produces.

    ``line_pull`` is the control quantity for the motor drive box, set only at the
    ``control_rate_hz`` ticks (None between them); ``turn_rate_demand_radps``,
    ``brake_sym`` and ``delta_a`` are what it was computed from (None between ticks
    and for a held output).  ``events`` are this call's human-readable reports.
    ``mission`` is the current mission, for the guidance's next cycle.
    """

    t_s: float
    line_pull: LinePullCommand | None
    source: str
    phase: str | None
    release_cluster: bool
    events: tuple[str, ...]
    mission: Mission
    held: bool = False
    turn_rate_demand_radps: float | None = None
    brake_sym: float | None = None
    delta_a: float | None = None



@functools.lru_cache(maxsize=32)
def _ground_limits(params: 'MasterParams') -> GroundCommandLimits:
    # Built (and validated) once per parameter set: master_step runs every physics step.
    return params._build_ground_limits()

def check_mission(mission: Mission | Mapping, params: MasterParams) -> Mission:
    """Validate a mission at injection and return it as a ``Mission``.

    A mapping goes through ``from_mapping(Mission, ...)`` (unknown keys, types, NaN and
    ranges); a ``Mission`` through ``validate``.  Extra checks: the loiter radius is at
    least ``params.min_loiter_radius_m``; the target and the loiter point are within
    ``mission_radius_m`` of the drop-zone origin; the final approach is shorter than
    the mission radius.  Raises ``ParameterError`` naming the field.
    """
    if isinstance(mission, Mapping):
        mission = from_mapping(Mission, mission)
    elif isinstance(mission, Mission):
        validate(mission)
    else:
        raise ParameterError('', f'expected a Mission or a mapping, got {type(mission).__name__}')
    r_min = params.min_loiter_radius_m
    if mission.loiter_radius_m < r_min:
        raise ParameterError(
            'loiter_radius_m',
            f'{mission.loiter_radius_m:g} m is tighter than {r_min:.1f} m = '
            f'nominal_airspeed_mps {params.nominal_airspeed_mps:g} / (loiter_turn_fraction '
            f'{params.loiter_turn_fraction:g} * turn-rate limit '
            f'{params.turn_rate_limit_radps:g} rad/s)')
    for name in ('target_ne_m', 'loiter_ne_m'):
        distance = math.hypot(*getattr(mission, name))
        if distance > params.mission_radius_m:
            raise ParameterError(name, f'{distance:.0f} m from the drop-zone origin, beyond '
                                       f'mission_radius_m {params.mission_radius_m:g} m')
    if mission.final_approach_length_m >= params.mission_radius_m:
        raise ParameterError('final_approach_length_m',
                             f'{mission.final_approach_length_m:g} m must be shorter than '
                             f'mission_radius_m {params.mission_radius_m:g} m')
    return mission


def master_init(mission: Mission | Mapping, params: MasterParams, t0_s: float
                ) -> MasterState:
    """Inject the mission (validated by ``check_mission``); the first output is at t0_s."""
    t0 = _checks.finite('master_init', 't0_s', t0_s)
    return MasterState(mission=check_mission(mission, params), t0_s=t0,
                       turn=turn_init(), allocation=allocation_init())


def _guidance_fault(cmd: object, t_s: float, params: MasterParams) -> str:
    """'' if ``cmd`` is usable, else what is wrong with it (naming the field)."""
    if cmd is None:
        return 'no guidance command'
    if not isinstance(cmd, GuidanceCommand):
        return f'guidance command is a {type(cmd).__name__}, not a GuidanceCommand'
    for name in ('t_s', 'turn_rate_demand_radps', 'brake_sym'):
        value = getattr(cmd, name)
        if not _checks.is_finite_number(value):
            return f'guidance {name} is {value!r}'
    if cmd.heading_demand_rad is not None and not _checks.is_finite_number(
            cmd.heading_demand_rad):
        return f'guidance heading_demand_rad is {cmd.heading_demand_rad!r}'
    if cmd.phase not in PHASES:
        return f'guidance phase {cmd.phase!r} is not one of {", ".join(PHASES)}'
    if not isinstance(cmd.release_cluster, bool):
        return f'guidance release_cluster is {cmd.release_cluster!r}, not a bool'
    age = t_s - cmd.t_s
    if age > params.max_guidance_age_s:
        return (f'guidance t_s {cmd.t_s:.2f} s is stale (age {age:.2f} s > '
                f'max_guidance_age_s {params.max_guidance_age_s:g} s)')
    if age < -params.max_command_future_s:
        return f'guidance t_s {cmd.t_s:.2f} s is ahead of the clock {t_s:.2f} s'
    return ''


def _measured_yaw_rate(nav: object) -> float | None:
    if not isinstance(nav, NavEstimate) or not nav.valid:
        return None
    return yaw_rate_ned_radps(nav.quat_frd_to_ned, nav.rates_frd_radps)


def _keep(log: tuple, entry: object, limit: int) -> tuple:
    log = log + (entry,)
    return log[-limit:] if len(log) > limit else log


def _retarget(mission: Mission, target_ne_m) -> tuple[Mission, bool]:
    """The mission with a new target; the loiter point follows if it was the target."""
    north, east = (float(v) for v in target_ne_m)
    moved = tuple(mission.loiter_ne_m) == tuple(mission.target_ne_m)
    return replace(mission, target_ne_m=(north, east),
                   loiter_ne_m=(north, east) if moved else mission.loiter_ne_m), moved


def _apply_ground(state: MasterState, cmd: GroundCommand, t: float,
                  params: MasterParams) -> tuple[MasterState, str]:
    """Apply an accepted ground command; the event text."""
    seq = cmd.seq
    counters = replace(state.counters, ground_accepted=state.counters.ground_accepted + 1)
    state = replace(state, last_seq=seq, counters=counters)
    if cmd.kind == 'new_target':
        mission, moved = _retarget(state.mission, cmd.target_ne_m)
        north, east = mission.target_ne_m
        note = ', loiter point moved with it' if moved else ''
        return (replace(state, mission=mission),
                f'ground command {seq}: new target ({north:g}, {east:g}) accepted{note}')
    if cmd.kind == 'manual_turn':
        rate, until = float(cmd.turn_rate_radps), t + float(cmd.duration_s)
        return (replace(state, override='manual_turn', override_turn_rate_radps=rate,
                        override_until_s=until, override_seq=seq),
                f'ground command {seq}: manual turn {rate:+.3f} rad/s for '
                f'{float(cmd.duration_s):g} s accepted (until t={until:.2f} s)')
    if cmd.kind == 'abort':
        release = params.abort_releases_cluster
        text = (f'ground command {seq}: abort accepted: wings level, brake_sym '
                f'{params.abort_brake_sym:g}' + (', cluster release requested' if release else ''))
        return (replace(state, override='abort', override_turn_rate_radps=0.0,
                        override_until_s=None, override_seq=seq,
                        release_requested=state.release_requested or release), text)
    # resume_auto
    was = state.override
    text = (f'ground command {seq}: resume_auto accepted: '
            + ('back to guidance' if was != 'none' else 'already on guidance'))
    return (replace(state, override='none', override_turn_rate_radps=None,
                    override_until_s=None, override_seq=None), text)


def _filtered_yaw_rate(previous, measured, dt, time_constant_s):
    """First-order low-pass of the measured yaw rate, updated at every call.

    The IMU rides in the payload, which twists against the canopy on its riser spring
    (the payload_yaw mode, ~2 s period): unfiltered, the turn loop chases that twist.
    """
    if measured is None:
        return previous
    if previous is None or time_constant_s <= 0.0:
        return measured
    return previous + (measured - previous) * dt / (time_constant_s + dt)


def master_step(state: MasterState, t_s: float, guidance_cmd: GuidanceCommand | None,
                nav: NavEstimate | None, ground_cmds: tuple[GroundCommand, ...],
                params: MasterParams, dt: float) -> tuple[MasterState, MasterOutput]:
    """One call of the master controller.

    Args:
        state: from ``master_init`` or the previous call.
        t_s: the master's clock at this call [s]; strictly increasing.
        guidance_cmd: the guidance's command for this cycle (None if none).
        nav: the navigation estimate (None or invalid: feed-forward turn control).
        ground_cmds: ground commands received since the previous call, in order.
        params: master parameters.
        dt: this call's step [s], > 0: the call covers (t_s - dt, t_s], which must not
            overlap the previous call.  The control law integrates over the time
            between outputs (t_s - previous output), not dt.

    Returns:
        (new state, output); ``output.line_pull`` is None between control ticks.

    Raises:
        ValueError if t_s or dt is not finite, dt <= 0 or the clock runs backwards.
    """
    owner = 'master_step'
    t = _checks.finite(owner, 't_s', t_s)
    dt = _checks.time_step(owner, dt)
    if state.t_last_s is not None and (t <= state.t_last_s
                                       or t - dt < state.t_last_s - _CLOCK_TOL_S):
        raise ValueError(f'{owner}: t_s {t!r} with dt {dt!r} overlaps the previous call '
                         f'at t_s {state.t_last_s!r}')
    events: list[str] = []
    state = replace(state, t_last_s=t, yaw_rate_filtered_radps=_filtered_yaw_rate(
        state.yaw_rate_filtered_radps, _measured_yaw_rate(nav), dt,
        params.turn.measurement_filter_s))

    # 1. Expired manual turn.
    if (state.override == 'manual_turn' and state.override_until_s is not None
            and t >= state.override_until_s - _TICK_TOL_S):
        events.append(f'manual turn (ground command {state.override_seq}) ended at '
                      f't={t:.2f} s: back to guidance')
        state = replace(state, override='none', override_turn_rate_radps=None,
                        override_until_s=None, override_seq=None)

    # 2. Ground commands.
    limits = params.ground_limits
    for cmd in tuple(ground_cmds or ()):
        ok, reason = validate_ground_command(cmd, t, state.last_seq, limits)
        if ok and cmd.kind == 'new_target':
            try:
                check_mission(_retarget(state.mission, cmd.target_ne_m)[0], params)
            except ParameterError as err:
                ok, reason = False, f'mission check: {err}'
        if ok:
            state, text = _apply_ground(state, cmd, t, params)
            events.append(text)
            continue
        seq, kind = getattr(cmd, 'seq', None), getattr(cmd, 'kind', None)
        events.append(f'ground command {seq} refused: {reason}')
        state = replace(state,
                        refused=_keep(state.refused, RefusedCommand(t, seq, kind, reason),
                                      params.max_log_entries),
                        counters=replace(state.counters,
                                         ground_refused=state.counters.ground_refused + 1))

    # 3. Guidance phase log.
    fault = _guidance_fault(guidance_cmd, t, params)
    if not fault and guidance_cmd.phase != state.phase:
        old = state.phase
        change = PhaseChange(float(guidance_cmd.t_s), guidance_cmd.phase,
                             f'guidance: {old} -> {guidance_cmd.phase}' if old
                             else 'guidance: first phase')
        events.append(f'phase {old} -> {guidance_cmd.phase} at t={guidance_cmd.t_s:.2f} s'
                      if old else
                      f'phase {guidance_cmd.phase} at t={guidance_cmd.t_s:.2f} s (first)')
        state = replace(state, phase=guidance_cmd.phase,
                        phase_log=_keep(state.phase_log, change, params.max_log_entries))
    if not fault and guidance_cmd.release_cluster and not state.release_requested:
        events.append(f'cluster release requested by guidance at t={t:.2f} s')
        state = replace(state, release_requested=True)

    source = 'ground' if state.override != 'none' else 'guidance'
    due = t >= state.t0_s + state.next_tick * params.control_period_s - _TICK_TOL_S
    if not due:
        return state, MasterOutput(t, None, source, state.phase, state.release_requested,
                                   tuple(events), state.mission)

    # 4. Control tick.
    next_tick = math.floor((t - state.t0_s) * params.control_rate_hz + _TICK_TOL_S) + 1
    ctrl_dt = (t - state.last_tick_s) if state.last_tick_s is not None \
        else params.control_period_s
    counters = replace(state.counters, outputs=state.counters.outputs + 1)
    state = replace(state, next_tick=next_tick, last_tick_s=t, counters=counters)

    if fault:
        state = replace(state, counters=replace(
            state.counters, guidance_faults=state.counters.guidance_faults + 1))
    limit = params.turn_rate_limit_radps
    clip_notes: list[str] = []
    if state.override == 'abort':
        demand, brake, priority = 0.0, params.abort_brake_sym, 'symmetric'
        if fault:
            events.append(f'{fault} (ignored during abort)')
    elif state.override == 'manual_turn':
        demand = state.override_turn_rate_radps
        if fault:
            brake = state.last_brake_sym
            events.append(f'{fault}: manual turn keeps the last valid brake_sym {brake:g}')
        else:
            brake = float(guidance_cmd.brake_sym)
        priority = 'symmetric' if state.phase == 'flare' else 'turn'
    elif fault:
        held = state.last_line_pull or LinePullCommand(
            state.allocation.left_m, state.allocation.right_m, False)
        events.append(f'{fault}: holding previous output '
                      f'(left {held.left_m:.3f} m, right {held.right_m:.3f} m)')
        state = replace(state, counters=replace(
            state.counters, held_outputs=state.counters.held_outputs + 1))
        return state, MasterOutput(t, held, source, state.phase, state.release_requested,
                                   tuple(events), state.mission, held=True)
    else:
        demand = float(guidance_cmd.turn_rate_demand_radps)
        brake = float(guidance_cmd.brake_sym)
        priority = 'symmetric' if state.phase == 'flare' else 'turn'

    if abs(demand) > limit:
        clip_notes.append(f'turn_rate_demand_radps {demand:+.3f} clipped to +-{limit:.3f}')
        demand = _checks.clip(demand, -limit, limit)
    if not 0.0 <= brake <= 1.0:
        clip_notes.append(f'brake_sym {brake:g} clipped to [0, 1]')
        brake = _checks.clip(brake, 0.0, 1.0)
    if clip_notes and not state.clipping:
        events.append(f'{source} demand out of limits: ' + '; '.join(clip_notes))
    elif state.clipping and not clip_notes:
        events.append(f'{source} demand back within limits')
    if not fault and state.override != 'abort':
        state = replace(state, last_brake_sym=brake)

    measured = _measured_yaw_rate(nav)
    if measured is not None and state.yaw_rate_filtered_radps is not None:
        measured = state.yaw_rate_filtered_radps
    if measured is None and not state.nav_fault:
        events.append('navigation yaw rate unavailable: turn control feed-forward only')
    elif measured is not None and state.nav_fault:
        events.append('navigation yaw rate back: turn control closed loop')
    turn_state, delta_a = turn_step(state.turn, demand, measured, params.turn, ctrl_dt)
    alloc_state, line_pull = allocation_step(state.allocation, brake, delta_a,
                                             params.allocation, ctrl_dt, priority)
    state = replace(state, turn=turn_state, allocation=alloc_state,
                    last_line_pull=line_pull, nav_fault=measured is None,
                    clipping=bool(clip_notes))
    return state, MasterOutput(t, line_pull, source, state.phase, state.release_requested,
                               tuple(events), state.mission, False, demand, brake, delta_a)
