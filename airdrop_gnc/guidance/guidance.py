"""The guidance step: phases, their switching conditions, and the demands each one makes.

Contract (python-control style, explicit time, no clocks inside)::

    state = guidance_init(mission, params, t0_s)
    state, command, changes = guidance_step(state, nav, wind, mission, params, t_s)

called at ~4 Hz.  ``command`` is a :class:`GuidanceCommand`; ``changes`` is a tuple of
:class:`PhaseChange` (the first step reports the initial phase, ``homing``).

"Height needed" is ``planner.height_needed_m`` from the pose ``turn_lag_s`` ahead: flare
height + the final leg at the nominal brake + the shortest air-mass (Dubins) path to the
final-leg entry + ``arrival_height_margin_m``.  The final leg is flown into the wind
(in calm air: along the bearing to the target while homing, then held); its planned
length is the mission's, lengthened so the entry clears the loiter circle by
``entry_clearance_turn_radii``.  "On the line" means within ``capture_heading_rad`` of the
final heading, within the capture cross-track corridor and short of the flare point.

Phases and switching conditions (checked in this order every step; several may fire in
one step, each is reported):

* ``homing``/``energy_management``/``final_approach`` -> ``homing`` when the mission's
  target, loiter point or final-leg length changes (the new mission is flown from here);
* any airborne phase -> ``landed`` when height <= ``landed_height_m``, or when |vertical
  speed| < ``landed_vertical_speed_mps`` for ``landed_confirm_s`` below the flare height;
* ``homing``/``energy_management``/``final_approach`` -> ``flare`` when height <=
  ``mission.flare_height_m``.  ``release_cluster`` (the landing decision) is true from
  that step on: the flare condition is the landing decision;
* ``homing`` -> ``final_approach`` when (a) height <= height needed (no energy to burn),
  or (b) on the line at least the mission's final length out and the brake alone can
  absorb the excess (straight-in), or (c) on the line passing the entry and brake +
  S-turns can absorb the excess (straight-in with S-turns);
* ``homing`` -> ``energy_management`` within loiter radius + ``homing_capture_turn_radii``
  turn radii of the loiter point, or on the line passing the entry too high for (c);
* ``energy_management`` -> ``final_approach`` when height <= height needed from the
  present point of the circle and a final-leg length matches the height from there (the
  loiter is left at the point of the circle where the prediction crosses the height
  left); or, when below the need, if no point of the next lap will meet it (or a lap has
  passed);
* ``final_approach`` -> ``energy_management`` (rare, after a wind or mission change) when
  even the longest final leg leaves more than a quarter loiter circle of air path.

Inside ``final_approach``: the *intercept* flies the first segment of the shortest Dubins
path (air mass, receding horizon) to the entry of a final leg whose length is re-solved
every step (``planner.solve_final_length``) so that the height is used up; once on the
line (unless the matched plan is a loop back to an entry behind) the *line* phase tracks
it (cross-track law), sets the glide slope to the flare point with symmetric brake
(``planner.final_glide_brake``), S-turns when the brake is not enough and flies a 360
when even S-turns would leave it far too high and there is room.

The *weave* (``weave_final``) covers what is left: high on the line, too close in for
S-turns (a cargo canopy's turn radius is a large part of its final leg), with a brake that
cannot steepen the glide enough.  Settled on the line (or converging onto it) more than
``weave_final_turn_radii + weave_room_turn_radii`` turn radii from the flare point, with
more than ``weave_trigger_height_m`` to spare over the shortest path back onto the line's
last ``weave_final_turn_radii`` turn radii, the vehicle turns ``weave_angle_rad`` off the
line (on the side it heads to) and holds that course while that shortest path back still
leaves path to spare, re-evaluated every step from the measured height and the pose
``turn_lag_s`` ahead (closed loop: a gust that lifts it lengthens the detour).  Then it
flies that path back (the intercept's receding-horizon Dubins path and committed final
turn), or the cross-track law when the way back would take a loop or more height than is
left, and captures the line again.

With ``terminal_pattern`` energy management is the *racetrack* of ``pattern.py``
instead of the loiter: ``homing`` -> ``energy_management`` within
``homing_capture_turn_radii`` turn radii of the upwind end of the downwind leg (or
beside the leg); on the leg, ``energy_management`` -> ``final_approach`` (the committed
180 deg turn final) when the height left drops to what that turn and the final leg from
its end need (``pattern.turn_final_need``), or, still high, when the final leg would be
``pattern_final_max_factor`` mission lengths.  Before that the excess is burnt in 360s
on the leg (``pattern.orbit_fits``) or in passes over the target
(``pattern.circuit_height_m``; the pass stays in ``energy_management`` and becomes the
final approach if on the way the brake can take what is left).  Low and off the leg,
the intercept above takes over; past the flare point high, the racetrack goes round
again.  The final heading is into the wind low-passed over ``wind_mean_time_s``,
re-aimed when that mean turns more than 20 deg.

Unusable navigation (``valid`` false or NaN/inf in position, velocity or heading): the
last brake is held with wings level (turn 0), the phase does not change and
``state.status`` says so; a flare in progress continues its brake schedule.  Commands are
always finite and clamped: |turn| <= ``turn_rate_limit_radps`` (the drift-down's within
``drift_down_turn_rate_limit_radps`` where that is larger: a reserve of turn beyond the
plans' rate), brake within [0, ``brake_sym_max``] (the flare: [0, 1]).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from airdrop_gnc.guidance import drift_down as dd
from airdrop_gnc.guidance import pattern as pt
from airdrop_gnc.guidance import planner as pl
from airdrop_gnc.guidance.command import GuidanceCommand, PhaseChange
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.guidance.params import GuidanceParams
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate

AIRBORNE = ('homing', 'energy_management', 'final_approach')
MIN_COURSE_SPEED_MPS = 1.0     # below this ground speed the course is not used
MIN_SINK_FOR_GLIDE_MPS = 0.5   # below this sink rate the measured glide is not used
S_TURN_PLANNING_ANGLE_FRACTION = 0.5   # decisions count on S-turns of half the largest angle
DUBINS_DIRECTION_HYSTERESIS_TURN_RADII = 0.2
RETURN_TO_LOITER_LAP_FRACTION = 0.25
EXIT_MISS_TOLERANCE_M = 1.0    # loiter exit at a jump: predicted uncorrectable miss accepted
EXIT_LOOKAHEAD_SAMPLES = 16    # points of the next loiter lap checked for an exit
CAPTURE_LENGTH_TOLERANCE_TURN_RADII = 0.5   # capture the line if the entry is this far behind
FINAL_TURN_STRAIGHT_TURN_RADII = 0.1   # commit to the turn onto the line when the straight
                                       # before it is this short
FINAL_TURN_RELEASE_TURN_RADII = 2.0    # give the committed turn up this far off the line
FINAL_TURN_MAX_RAD = 1.1 * math.pi   # no commitment to a loop (its end is not a tangency)
WEAVE_SIDE_HEADING_RAD = math.radians(5.0)   # heading error that picks the weave's side
WEAVE_RETURN_MAX_TURN_RAD = math.pi          # a return turning more is a loop: not flown
UPWIND_PASS_HEADING_RAD = math.pi / 3.0   # pattern_upwind_pass: heading this near the line
WIND_ID_MAX_RAD = 2.0 * math.pi   # wind_id_turn: at most this much turning
CRAB_WIND_STALE_S = 2.0        # a crab-wind low-pass older than this restarts
CRAB_CORRIDOR_SLOPE = 0.3      # crab reversals within this fraction of the distance left
CRAB_MIN_HALF_WIDTH_M = 10.0   # the crab corridor's half-width, at least
CRAB_PLAN_ANGLE_FRACTION = 0.9   # decisions count on the crab at this much of its
                                  # largest offset
CRAB_MIN_LOOKAHEAD_M = 15.0    # the line's lookahead shrinks with the distance, to this


@dataclass(frozen=True)
class GuidanceState:
    """Everything guidance remembers between steps (diagnostics included)."""

    mission: Mission
    command: GuidanceCommand
    phase: str = 'homing'
    started: bool = False
    t_last_s: float = 0.0
    t_phase_start_s: float = 0.0
    approach_heading_rad: float | None = None   # final-leg heading (into the wind)
    on_final_line: bool = False
    final_line_heading_rad: float | None = None  # latched at capture
    final_length_m: float | None = None          # planned final-leg length [m]
    first_turn_sign: int = 0                     # Dubins direction hysteresis
    final_turn_sign: int = 0                     # committed to the turn onto the line
    pattern_side: int = 0                        # racetrack: +1 downwind leg right of the line
    pattern_heading_rad: float | None = None     # racetrack: final heading latched for it
    pattern_pass: bool = False                   # racetrack: on the line, too high, going round
    s_turn_sign: int = 0                         # 0: no S-turn
    weave_sign: int = 0                          # outward leg off the final line: its side
    weave_return: bool = False                   # flying back onto the line after it
    brake_trim: float = 0.0                      # final line: integral of the glide error
    loop_left_rad: float | None = None           # a 360 on the final line in progress
    loop_last_heading_rad: float | None = None
    flare_start_s: float | None = None
    flare_start_brake: float = 0.0
    flare_heading_rad: float | None = None
    release_cluster: bool = False
    still_since_s: float | None = None
    below_need_since_s: float | None = None      # energy management: below the need since
    height_needed_m: float | None = None         # latest prediction (margin included)
    height_excess_m: float | None = None
    loiter_radius_m: float | None = None         # effective (widened for wind)
    sink_est_mps: float | None = None            # adapted brakes-off sink rate
    last_wind_ne_mps: tuple[float, float] | None = None   # last converged wind estimate
    wind_mean_ne_mps: tuple[float, float] | None = None   # its low-pass (racetrack heading)
    air_course_rad: float | None = None          # course of the air-relative velocity
    turn_rate_est_radps: float | None = None     # filtered rate of that course
    airspeed_est_mps: float | None = None        # adapted brakes-off airspeed
    sink_var_m2ps2: float | None = None          # variance of the vertical speed about it
                                                 # [m^2/s^2] (the gust level)
    crab_wind_ne_mps: tuple[float, float] | None = None   # final_crab: fast wind [m/s]
    crab_sink_mps: float | None = None           # final_crab: fast sink rate [m/s]
    crab_wind_t_s: float | None = None
    close_crab: bool = False                     # crab_when_close: crabbing to the end
    drift_down: bool = False                     # drift-down approach engaged (latched)
    drift_side: int = 0                          # its spiral side (0: not chosen yet)
    drift_sink_mps: float | None = None          # its slow mean sink rate [m/s]
    wind_id: bool | None = None                  # wind_id_turn: flying it (None: undecided)
    wind_id_turned_rad: float = 0.0              # heading turned so far
    wind_id_last_heading_rad: float | None = None
    status: str = 'ok'


@dataclass(frozen=True)
class _Ctx:
    """One step's inputs, unpacked."""

    t_s: float
    pos_ne_m: tuple[float, float]
    height_m: float
    heading_rad: float
    v_down_mps: float
    ground_speed_mps: float
    ground_vel_ne_mps: tuple[float, float]
    wind_ne_mps: tuple[float, float]
    mission: Mission
    params: GuidanceParams
    wind_note: str = ''
    plan_pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    plan_height_m: float = 0.0

    def status(self, text: str) -> str:
        return f'{text}; {self.wind_note}' if self.wind_note else text


def _lead_pose(pos_ne_m, heading_rad, turn_rate_radps, airspeed_mps, wind_ne_mps, lead_s):
    """Pose ``lead_s`` ahead at the present turn rate (arc in the air mass + drift)."""
    n, e = pos_ne_m
    if abs(turn_rate_radps) * lead_s < 1e-6:
        n += airspeed_mps * lead_s * math.cos(heading_rad)
        e += airspeed_mps * lead_s * math.sin(heading_rad)
        psi = heading_rad
    else:
        psi = heading_rad + turn_rate_radps * lead_s
        rad = airspeed_mps / turn_rate_radps
        n += rad * (math.sin(psi) - math.sin(heading_rad))
        e -= rad * (math.cos(psi) - math.cos(heading_rad))
    return (n + wind_ne_mps[0] * lead_s, e + wind_ne_mps[1] * lead_s, psi)


def guidance_init(mission: Mission, params: GuidanceParams, t0_s: float) -> GuidanceState:
    """Guidance before its first step: homing, zero demands."""
    del params  # nothing to precompute; kept for the uniform contract
    cmd = GuidanceCommand(t_s=t0_s, phase='homing', turn_rate_demand_radps=0.0, brake_sym=0.0)
    return GuidanceState(mission=mission, command=cmd, t_last_s=t0_s, t_phase_start_s=t0_s)


# --- input checks -------------------------------------------------------------------------

def _finite(a) -> bool:
    try:
        return bool(np.all(np.isfinite(np.asarray(a, dtype=float))))
    except (TypeError, ValueError):
        return False


def _nav_usable(nav: NavEstimate | None) -> bool:
    if nav is None or not bool(nav.valid):
        return False
    return (_finite(nav.position_ned_m) and _finite(nav.velocity_ned_mps)
            and _finite(nav.heading_rad)
            and np.shape(nav.position_ned_m) == (3,) and np.shape(nav.velocity_ned_mps) == (3,))


def _wind_ne(wind: WindEstimate | None) -> tuple[tuple[float, float], bool]:
    if wind is None or not bool(wind.converged) or not _finite(wind.wind_ned_mps):
        return (0.0, 0.0), False
    w = np.asarray(wind.wind_ned_mps, dtype=float)
    return (float(w[0]), float(w[1])), True


# --- small helpers ---------------------------------------------------------------------------

def _wind_mean(state: GuidanceState, params: GuidanceParams, wind_ne, t_s: float):
    """First-order low-pass (``wind_mean_time_s``) of the converged wind estimate."""
    mean = state.wind_mean_ne_mps
    if mean is None:
        return wind_ne
    a = min(1.0, max(0.0, t_s - state.t_last_s) / params.wind_mean_time_s)
    return (mean[0] + a * (wind_ne[0] - mean[0]), mean[1] + a * (wind_ne[1] - mean[1]))


def _enter(state: GuidanceState, phase: str, t_s: float, reason: str):
    state = replace(state, phase=phase, t_phase_start_s=t_s, first_turn_sign=0, s_turn_sign=0,
                    close_crab=False,
                    final_turn_sign=0, weave_sign=0, weave_return=False,
                    brake_trim=0.0,
                    loop_left_rad=None, loop_last_heading_rad=None, below_need_since_s=None,
                    on_final_line=False if phase in ('homing', 'energy_management')
                    else state.on_final_line,
                    pattern_pass=False if phase in ('homing', 'energy_management')
                    else state.pattern_pass)
    return state, PhaseChange(t_s=t_s, phase=phase, reason=reason)


def _clamp(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def _command(ctx_t: float, state: GuidanceState, params: GuidanceParams, turn: float,
             brake: float, heading: float | None, brake_cap: float,
             turn_limit_radps: float | None = None) -> GuidanceCommand:
    """Clamped, NaN-free command (turn within ``turn_limit_radps``, default the params')."""
    lim = params.turn_rate_limit_radps if turn_limit_radps is None else turn_limit_radps
    turn = 0.0 if not math.isfinite(turn) else _clamp(turn, -lim, lim)
    if not math.isfinite(brake):
        brake = state.command.brake_sym
    brake = _clamp(brake, 0.0, brake_cap)
    if heading is not None:
        heading = pl.wrap_pi(heading) if math.isfinite(heading) else None
    return GuidanceCommand(t_s=ctx_t, phase=state.phase, turn_rate_demand_radps=turn,
                           brake_sym=brake, heading_demand_rad=heading,
                           release_cluster=state.release_cluster)


def _heading_turn(psi_d: float, psi: float, params: GuidanceParams, ff: float = 0.0) -> float:
    return ff + params.heading_gain_per_s * pl.wrap_pi(psi_d - psi)


def _flare_brake(state: GuidanceState, params: GuidanceParams, t_s: float) -> float:
    ramp = params.flare_ramp_s
    frac = 1.0 if ramp <= 0.0 else _clamp((t_s - state.flare_start_s) / ramp, 0.0, 1.0)
    return state.flare_start_brake + (params.flare_brake_sym - state.flare_start_brake) * frac


# --- the step ------------------------------------------------------------------------------

def guidance_step(state: GuidanceState, nav: NavEstimate | None, wind: WindEstimate | None,
                  mission: Mission, params: GuidanceParams, t_s: float):
    """One guidance update at time ``t_s`` [s].  Returns (state, GuidanceCommand,
    tuple[PhaseChange, ...])."""
    changes: list[PhaseChange] = []
    if not state.started:
        state = replace(state, started=True, t_phase_start_s=t_s)
        changes.append(PhaseChange(t_s=t_s, phase=state.phase, reason='guidance engaged'))

    if not _nav_usable(nav):
        state, cmd = _hold(state, params, t_s)
        return replace(state, t_last_s=t_s), cmd, tuple(changes)

    pos = np.asarray(nav.position_ned_m, dtype=float)
    vel = np.asarray(nav.velocity_ned_mps, dtype=float)
    wind_ne, wind_ok = _wind_ne(wind)
    wind_note = ''
    if wind_ok:
        state = replace(state, last_wind_ne_mps=wind_ne,
                        wind_mean_ne_mps=_wind_mean(state, params, wind_ne, t_s))
    elif state.last_wind_ne_mps is not None:
        # the estimator lost convergence (its covariance grows on long straight legs): the
        # air mass has not stopped moving, keep planning with its last converged estimate
        wind_ne, wind_note = state.last_wind_ne_mps, 'wind not converged: last estimate held'
    else:
        forecast = mission.wind_forecast() if params.forecast_until_converged else None
        if forecast is None:
            wind_note = 'wind not converged: planning in still air'
        else:
            # the forecast stands in for an estimate not yet converged
            wind_ne = forecast.at(max(float(-pos[2]), 0.0))
            wind_note = 'wind not converged: planning on the forecast'
    rates = np.asarray(nav.rates_frd_radps, dtype=float)
    turn_rate = float(rates[2]) if rates.shape == (3,) and math.isfinite(rates[2]) else 0.0
    state, turn_rate = _turn_rate_estimate(state, params, vel, wind_ne, turn_rate, t_s)
    pos_ne, heading = (float(pos[0]), float(pos[1])), float(nav.heading_rad)
    brake = state.command.brake_sym
    state = _adapt_glide(state, params, float(vel[2]), wind, wind_ok, t_s)
    params = _adapted(params, state)
    ctx = _Ctx(t_s=t_s, pos_ne_m=pos_ne, height_m=float(-pos[2]),
               heading_rad=heading, v_down_mps=float(vel[2]),
               ground_speed_mps=float(math.hypot(vel[0], vel[1])),
               ground_vel_ne_mps=(float(vel[0]), float(vel[1])), wind_ne_mps=wind_ne,
               mission=mission, params=params,
               wind_note=wind_note,
               plan_pose=_lead_pose(pos_ne, heading, turn_rate, params.airspeed_at(brake),
                                    wind_ne, params.turn_lag_s),
               plan_height_m=float(-pos[2]) - params.sink_at(brake) * params.turn_lag_s)

    # a new mission is flown to from here
    if mission != state.mission:
        old = state.mission
        moved = (mission.target_ne_m != old.target_ne_m or mission.loiter_ne_m != old.loiter_ne_m
                 or mission.final_approach_length_m != old.final_approach_length_m)
        state = replace(state, mission=mission)
        if moved and state.phase in AIRBORNE:
            state = replace(state, approach_heading_rad=None, final_line_heading_rad=None,
                            final_length_m=None, pattern_side=0, pattern_heading_rad=None,
                            drift_down=False, drift_side=0, drift_sink_mps=None)
            state, ch = _enter(state, 'homing', t_s,
                               f'new mission: target ({mission.target_ne_m[0]:.0f}, '
                               f'{mission.target_ne_m[1]:.0f}) m')
            changes.append(ch)

    state = replace(state, approach_heading_rad=_approach_heading(state, ctx))

    # touchdown, then flare (both override the phase logic)
    state, ch = _check_landed(state, ctx)
    if ch:
        changes.append(ch)
    if state.phase in AIRBORNE and ctx.height_m <= mission.flare_height_m:
        held = (state.final_line_heading_rad if state.on_final_line else ctx.heading_rad)
        state = replace(state, flare_start_s=t_s, flare_start_brake=state.command.brake_sym,
                        flare_heading_rad=held, release_cluster=True)
        state, ch = _enter(state, 'flare', t_s,
                           f'height {ctx.height_m:.1f} m <= flare height '
                           f'{mission.flare_height_m:.1f} m: flare, release cluster')
        changes.append(ch)

    if _drift_down_due(state, ctx):
        if not state.drift_down:
            wind = math.hypot(*ctx.wind_ne_mps)
            state = replace(state, drift_down=True, drift_side=0)
            # its hold is the energy management; its last seconds, the final approach
            state, ch = _enter(state, 'energy_management', t_s,
                               f'wind {wind:.1f} m/s, {wind / params.airspeed_mps:.2f} of the '
                               f'airspeed, gusty: drift-down approach onto the target, '
                               f'holding station')
            changes.append(ch)
        state, cmd, more = _drift_down(state, ctx)
    else:
        handler = {'homing': _homing, 'energy_management': _energy_management,
                   'final_approach': _final_approach, 'flare': _flare, 'landed': _landed}
        state, cmd, more = handler[state.phase](state, ctx)
    changes.extend(more)
    state = replace(state, command=cmd, t_last_s=t_s)
    return state, cmd, tuple(changes)


def _turn_rate_estimate(state: GuidanceState, params: GuidanceParams, vel, wind_ne,
                        yaw_rate: float, t_s: float):
    """Turn rate for the lead pose: the low-passed rate of the course of the air-relative
    velocity (ground velocity minus the wind estimate).  The body yaw rate is not used
    directly: the IMU sits on the payload, which twists on its riser (a swing of a few
    seconds), and that rate times the lead time would swing the planned pose."""
    an, ae = float(vel[0]) - wind_ne[0], float(vel[1]) - wind_ne[1]
    if not (math.isfinite(an) and math.isfinite(ae)) or math.hypot(an, ae) < MIN_COURSE_SPEED_MPS:
        return state, yaw_rate
    course = math.atan2(ae, an)
    dt = t_s - state.t_last_s
    est = state.turn_rate_est_radps
    if state.air_course_rad is None or est is None or dt <= 0.0 or dt > 2.0:
        est = yaw_rate if est is None else est
    else:
        raw = pl.wrap_pi(course - state.air_course_rad) / dt
        tau = params.turn_rate_filter_s
        a = 1.0 if tau <= 0.0 else 1.0 - math.exp(-dt / tau)
        est = est + a * (raw - est)
    return replace(state, air_course_rad=course, turn_rate_est_radps=est), est


def _adapt_glide(state: GuidanceState, params: GuidanceParams, v_down_mps: float,
                 wind: WindEstimate | None, wind_ok: bool, t_s: float) -> GuidanceState:
    """Low-pass the brakes-off sink rate (from the vertical speed) and airspeed (from the
    wind estimate) the vehicle actually flies, so the planner's glide follows the real
    vehicle (first-order filter, ``glide_adapt_time_s``, within ``glide_adapt_limit``)."""
    if not params.adapt_glide or state.phase not in AIRBORNE or not state.started:
        return state
    sink = params.sink_rate_mps if state.sink_est_mps is None else state.sink_est_mps
    speed = params.airspeed_mps if state.airspeed_est_mps is None else state.airspeed_est_mps
    dt = t_s - state.t_last_s
    if dt <= 0.0:
        return replace(state, sink_est_mps=sink, airspeed_est_mps=speed)
    a = 1.0 - math.exp(-dt / params.glide_adapt_time_s)
    b = state.command.brake_sym
    lim = params.glide_adapt_limit
    var = state.sink_var_m2ps2
    if math.isfinite(v_down_mps) and v_down_mps > 0.0:
        meas = v_down_mps / (1.0 + params.sink_change_full_brake * b)
        sink = _clamp(sink + a * (meas - sink), (1.0 - lim) * params.sink_rate_mps,
                      (1.0 + lim) * params.sink_rate_mps)
        a_var = 1.0 - math.exp(-dt / params.gust_sigma_time_s)
        dev2 = (meas - sink) ** 2
        var = dev2 if var is None else var + a_var * (dev2 - var)
    if wind_ok and math.isfinite(wind.airspeed_mps) and wind.airspeed_mps > 0.0:
        meas = wind.airspeed_mps / (1.0 + params.airspeed_change_full_brake * b)
        speed = _clamp(speed + a * (meas - speed), (1.0 - lim) * params.airspeed_mps,
                       (1.0 + lim) * params.airspeed_mps)
    return replace(state, sink_est_mps=sink, airspeed_est_mps=speed, sink_var_m2ps2=var)


def _adapted(params: GuidanceParams, state: GuidanceState) -> GuidanceParams:
    """The parameters with the sink rate and airspeed the vehicle flies, and in gusty air
    (``final_crab``) the racetrack's sink margin raised by ``crab_gust_margin_sigmas``."""
    if state.sink_est_mps is None and state.airspeed_est_mps is None:
        return params
    sink = state.sink_est_mps or params.sink_rate_mps
    margin = params.pattern_sink_margin
    if params.final_crab and params.crab_gust_margin_sigmas > 0.0 and _gusty(state, params):
        margin = min(1.0, margin + params.crab_gust_margin_sigmas
                     * math.sqrt(state.sink_var_m2ps2) / sink)
    return replace(params, sink_rate_mps=sink,
                   airspeed_mps=state.airspeed_est_mps or params.airspeed_mps,
                   pattern_sink_margin=margin)


def _hold(state: GuidanceState, params: GuidanceParams, t_s: float):
    last = state.command
    if state.phase == 'flare' and state.flare_start_s is not None:
        brake, status = _flare_brake(state, params, t_s), 'nav invalid: flare continues'
    elif state.phase == 'landed':
        brake, status = 0.0, 'nav invalid: landed'
    else:
        brake, status = last.brake_sym, 'nav invalid: holding last brake, wings level'
    state = replace(state, status=status)
    cmd = _command(t_s, state, params, 0.0, brake, None, 1.0)
    return replace(state, command=cmd), cmd


def _approach_heading(state: GuidanceState, ctx: _Ctx) -> float:
    """Final-leg heading: into the wind when there is some.  In calm air, while homing
    (and more than two turn radii out), the bearing from the vehicle to the target, so
    the vehicle homes along the extended final line; then held."""
    if state.on_final_line and state.final_line_heading_rad is not None:
        return state.final_line_heading_rad
    if ctx.params.terminal_pattern and state.pattern_heading_rad is not None:
        return state.pattern_heading_rad
    wn, we = ctx.wind_ne_mps
    if math.hypot(wn, we) > ctx.params.calm_wind_mps:
        return pl.into_wind_heading(ctx.wind_ne_mps)
    tn, te = ctx.mission.target_ne_m
    dn, de = tn - ctx.pos_ne_m[0], te - ctx.pos_ne_m[1]
    far = math.hypot(dn, de) > 2.0 * ctx.params.turn_radius_m
    if state.approach_heading_rad is None or (state.phase == 'homing' and far):
        return math.atan2(de, dn) if math.hypot(dn, de) > 1.0 else ctx.heading_rad
    return state.approach_heading_rad


def _check_landed(state: GuidanceState, ctx: _Ctx):
    if state.phase == 'landed':
        return state, None
    p = ctx.params
    low = state.phase == 'flare' or ctx.height_m <= ctx.mission.flare_height_m
    still_since = state.still_since_s
    if low and abs(ctx.v_down_mps) < p.landed_vertical_speed_mps:
        still_since = ctx.t_s if still_since is None else still_since
    else:
        still_since = None
    state = replace(state, still_since_s=still_since)
    if ctx.height_m <= p.landed_height_m:
        reason = f'height {ctx.height_m:.2f} m <= {p.landed_height_m:.2f} m'
    elif still_since is not None and ctx.t_s - still_since >= p.landed_confirm_s:
        reason = (f'vertical speed {ctx.v_down_mps:.2f} m/s below '
                  f'{p.landed_vertical_speed_mps:.2f} m/s for {ctx.t_s - still_since:.1f} s')
    else:
        return state, None
    return _enter(state, 'landed', ctx.t_s, reason)


def _plan_needed(state: GuidanceState, ctx: _Ctx):
    """Approach geometry and the height the nominal approach needs from here."""
    radius = pl.loiter_radius_m(ctx.mission, ctx.params, math.hypot(*ctx.wind_ne_mps))
    approach = pl.make_approach(ctx.mission, ctx.params, state.approach_heading_rad,
                                ctx.wind_ne_mps, loiter_radius=radius)
    h_need, _ = pl.height_needed_m(ctx.plan_pose, approach, approach.nominal_length_m,
                                   ctx.wind_ne_mps, ctx.params)
    h_need += ctx.height_m - ctx.plan_height_m   # the height the lead time takes
    state = replace(state, height_needed_m=h_need, height_excess_m=ctx.height_m - h_need,
                    loiter_radius_m=radius)
    return state, approach, h_need, radius


# --- phases --------------------------------------------------------------------------------

def _enter_then(state: GuidanceState, ctx: _Ctx, phase: str, reason: str, fly):
    """Enter ``phase`` (logged with ``reason``) and fly this step with ``fly``."""
    state, ch = _enter(state, phase, ctx.t_s, reason)
    state, cmd, more = fly(state, ctx)
    return state, cmd, (ch,) + more


def _enter_final_line(state: GuidanceState, ctx: _Ctx, approach, length_m: float,
                      reason: str):
    """Homing straight onto the final line, already on it, ``length_m`` from the target."""
    state = replace(state, on_final_line=True, final_line_heading_rad=approach.heading_rad,
                    final_length_m=length_m)
    return _enter_then(state, ctx, 'final_approach', reason, _final_approach)


def _homing(state: GuidanceState, ctx: _Ctx):
    p = ctx.params
    state, approach, h_need, radius = _plan_needed(state, ctx)
    if p.terminal_pattern and p.pattern_homing_need and _gusty(state, p):
        h_need = _racetrack_entry_need_m(state, ctx)
        state = replace(state, height_needed_m=h_need, height_excess_m=ctx.height_m - h_need)
    if ctx.height_m <= h_need:
        return _enter_then(state, ctx, 'final_approach',
                           f'height {ctx.height_m:.0f} m <= {h_need:.0f} m the approach needs: '
                           f'no energy to burn', _final_approach)
    state, wind_id = _wind_id_due(state, ctx, h_need)
    if wind_id:
        return _wind_id(state, ctx)
    line = _straight_in(state, ctx, approach)
    if line is not None:
        return _enter_final_line(state, ctx, approach, line,
                                 f'on the extended final line, {line:.0f} m out, within the '
                                 f'glide-slope authority: straight-in final')
    along = _on_line(ctx, approach)
    passing_entry = along is not None and along <= approach.nominal_length_m
    if passing_entry and _line_can_absorb(ctx, approach, along):
        # homing along the extended final line and passing its entry: every metre further
        # costs two of path to come back, so if brake and S-turns can burn the excess on
        # the line, fly it straight in (else loiter: the excess pays for the way back)
        return _enter_final_line(state, ctx, approach, along,
                                 f'passing the final-leg entry inbound, '
                                 f'{ctx.height_m - h_need:.0f} m to burn on the line: '
                                 f'straight-in final with S-turns')
    if p.terminal_pattern:
        return _homing_to_pattern(state, ctx)
    cn, ce = ctx.mission.loiter_ne_m
    dn, de = cn - ctx.pos_ne_m[0], ce - ctx.pos_ne_m[1]
    dist = math.hypot(dn, de)
    capture = radius + p.homing_capture_turn_radii * p.turn_radius_m
    if dist <= capture or passing_entry:
        where = (f'{dist:.0f} m from the loiter point (<= {capture:.0f} m)' if dist <= capture
                 else 'passing the final-leg entry inbound, too high for the line')
        return _enter_then(state, ctx, 'energy_management',
                           f'{where}, {ctx.height_m - h_need:.0f} m to burn', _energy_management)
    course = math.atan2(de, dn)
    psi_d = pl.heading_for_course(course, p.airspeed_mps, ctx.wind_ne_mps)
    turn = _heading_turn(psi_d, ctx.heading_rad, p)
    state = replace(state, status=ctx.status(f'homing, {dist:.0f} m to the loiter point'))
    return state, _command(ctx.t_s, state, p, turn, 0.0, psi_d, p.brake_sym_max), ()


def _racetrack_entry_need_m(state: GuidanceState, ctx: _Ctx) -> float:
    """Height [m] the racetrack needs from here: the way to its entry, then onto the
    downwind leg and the turn final onto the shortest final leg (the loiter's nominal
    approach, a Dubins path and a final leg the loiter circle lengthens, asks far more
    in a strong wind)."""
    p = ctx.params
    _, approach, side = _pattern_approach(replace(state, pattern_heading_rad=None), ctx)
    en, ee = pt.entry_ne_m(approach, p, side)
    dn, de = en - ctx.plan_pose[0], ee - ctx.plan_pose[1]
    speed = max(pl.ground_speed_along(p.airspeed_mps, ctx.wind_ne_mps, math.atan2(de, dn)),
                pl.MIN_GROUND_SPEED_MPS)
    min_end = p.final_leg_min_fraction * approach.mission_length_m
    entry_pose = (en, ee, approach.heading_rad + math.pi)
    return (ctx.height_m - ctx.plan_height_m + p.sink_rate_mps * math.hypot(dn, de) / speed
            + pt.join_need_m(approach, p, side, entry_pose, min_end, ctx.wind_ne_mps))


def _wind_id_due(state: GuidanceState, ctx: _Ctx, h_need: float):
    """``wind_id_turn``: in gusty air, or air whose wind the ground speed already shows
    (``wind_id_ground_speed_mps``), before the wind estimate has ever converged, once the
    height leaves the whole turn to spare: turn until it converges or the heading has
    gone round ``WIND_ID_MAX_RAD``.  Decided once.  (state, due)."""
    p = ctx.params
    if not p.wind_id_turn or state.wind_id is False:
        return state, False
    if state.wind_id is None:
        if state.last_wind_ne_mps is not None:
            return replace(state, wind_id=False), False
        if not _gusty(state, p) and not _windy(ctx):
            return state, False             # undecided: smooth, calm-looking air so far
        t_turn = WIND_ID_MAX_RAD / p.plan_turn_rate_radps
        state = replace(state, wind_id=ctx.height_m - h_need >= p.sink_rate_mps * t_turn)
    due = (state.wind_id and state.last_wind_ne_mps is None
           and state.wind_id_turned_rad < WIND_ID_MAX_RAD)
    if state.wind_id and not due:
        state = replace(state, wind_id=False)
    return state, due


def _windy(ctx: _Ctx) -> bool:
    """``wind_id_ground_speed_mps``: the ground speed alone shows a wind."""
    gate = ctx.params.wind_id_ground_speed_mps
    return gate > 0.0 and abs(ctx.ground_speed_mps - ctx.params.airspeed_mps) > gate


def _wind_id(state: GuidanceState, ctx: _Ctx):
    """Turn the loiter's way at the planned rate: the wind estimator needs the heading to
    sweep before it converges, and a racetrack planned in still air is carried far off
    by a strong wind."""
    p = ctx.params
    last = state.wind_id_last_heading_rad
    turned = state.wind_id_turned_rad + (0.0 if last is None else
                                         abs(pl.wrap_pi(ctx.heading_rad - last)))
    lam = 1.0 if p.loiter_direction == 'clockwise' else -1.0
    state = replace(state, wind_id_turned_rad=turned, wind_id_last_heading_rad=ctx.heading_rad,
                    status=ctx.status(f'homing: turning to find the wind, '
                                      f'{math.degrees(turned):.0f} deg turned'))
    return state, _command(ctx.t_s, state, p, lam * p.plan_turn_rate_radps, 0.0, None,
                           p.brake_sym_max), ()


def _on_line(ctx: _Ctx, approach: pl.Approach, wide: bool = False,
             heading_factor: float = 1.0) -> float | None:
    """Distance to the flare point if the vehicle is inbound on the final line (heading and
    cross-track within the capture corridor, short of the flare point), else None."""
    p = ctx.params
    heading_err = pl.wrap_pi(ctx.heading_rad - approach.heading_rad)
    cross = approach.cross_track_m(ctx.pos_ne_m)
    along = approach.along_to_flare_m(ctx.pos_ne_m)
    corridor = max(p.capture_cross_track_min_m,
                   p.capture_cross_track_turn_radii * p.turn_radius_m)
    tol = p.capture_heading_rad * heading_factor
    if wide:     # at the end of a committed turn onto the line (its rate still dying out)
        corridor = FINAL_TURN_RELEASE_TURN_RADII * p.turn_radius_m
    if abs(heading_err) <= tol and abs(cross) <= corridor and along > 0.0:
        return along
    return None


def _straight_in(state: GuidanceState, ctx: _Ctx, approach: pl.Approach) -> float | None:
    """While homing along the extended final line (calm air: the default final heading
    is the bearing to the target), the excess may be too small for a loiter but within
    what the brake can absorb on the line: then fly it straight in (else the entry would
    pass behind the vehicle and the loop back might cost more than the excess).  Returns
    the leg length or None."""
    p = ctx.params
    along = _on_line(ctx, approach)
    h_avail = ctx.height_m - ctx.mission.flare_height_m
    if along is None or along < ctx.mission.final_approach_length_m or h_avail <= 0.0:
        return None
    _, glide_max = pl.final_glide_brake(along / h_avail, approach.heading_rad,
                                        ctx.wind_ne_mps, p)
    return along if along / h_avail >= glide_max else None


def _exit_plan_ok(ctx: _Ctx, approach: pl.Approach) -> bool:
    """Is there a plan from here whose final-leg length matches the height left?  The
    needed height also rises by a jump where the short path to the entry ceases to exist;
    leaving the loiter there would end short (or, after a loop, high): keep circling."""
    p = ctx.params
    sol = pl.solve_final_length(ctx.plan_pose, ctx.plan_height_m, approach, ctx.wind_ne_mps, p)
    if sol.status == 'matched':
        return True
    if sol.status == 'jump':   # acceptable if the final leg can absorb the better side
        sol = pl.resolve_jump(sol, approach, ctx.wind_ne_mps, p)
        return pl.predicted_miss_m(sol, approach, ctx.wind_ne_mps, p) <= EXIT_MISS_TOLERANCE_M
    return False


def _exit_ahead(ctx: _Ctx, approach: pl.Approach, radius: float) -> bool:
    """Will some point of the next loiter lap meet the need with the height left there?
    (Samples the circle ahead; the height falls at the sink rate over the ground-track
    time.)  If none will, circling on only makes it worse."""
    p = ctx.params
    lam = 1.0 if p.loiter_direction == 'clockwise' else -1.0
    cn, ce = ctx.mission.loiter_ne_m
    gamma = math.atan2(ctx.pos_ne_m[1] - ce, ctx.pos_ne_m[0] - cn)
    step = 2.0 * math.pi / EXIT_LOOKAHEAD_SAMPLES
    t = 0.0
    for _ in range(EXIT_LOOKAHEAD_SAMPLES):
        course = gamma + lam * (math.pi / 2.0 + step / 2.0)
        gs = max(pl.ground_speed_along(p.airspeed_mps, ctx.wind_ne_mps, course),
                 pl.MIN_GROUND_SPEED_MPS)
        t += radius * step / gs
        gamma += lam * step
        course = gamma + lam * math.pi / 2.0
        pose = (cn + radius * math.cos(gamma), ce + radius * math.sin(gamma),
                pl.heading_for_course(course, p.airspeed_mps, ctx.wind_ne_mps))
        h_need, _ = pl.height_needed_m(pose, approach, approach.nominal_length_m,
                                       ctx.wind_ne_mps, p)
        if h_need <= ctx.height_m - p.sink_rate_mps * t:
            return True
    return False


def _line_can_absorb(ctx: _Ctx, approach: pl.Approach, along: float) -> bool:
    """Can brake and S-turns burn the excess on the line from ``along`` metres out?  (Decided
    with S-turns of half the largest angle: the straight-in has to hold on to margin.)"""
    h_avail = ctx.height_m - ctx.mission.flare_height_m
    if h_avail <= 0.0:
        return True
    un, ue = approach.unit_ne
    w_along = un * ctx.wind_ne_mps[0] + ue * ctx.wind_ne_mps[1]
    glide_s = pl.s_turn_glide(ctx.params, w_along, S_TURN_PLANNING_ANGLE_FRACTION
                              * ctx.params.s_turn_max_angle_rad)
    return along / h_avail >= glide_s * ctx.params.s_turn_trigger_ratio


def _energy_management(state: GuidanceState, ctx: _Ctx):
    p = ctx.params
    if p.terminal_pattern:
        return _racetrack(state, ctx)
    state, approach, h_need, radius = _plan_needed(state, ctx)
    below = ctx.height_m <= h_need
    since = (state.below_need_since_s if state.below_need_since_s is not None else ctx.t_s) \
        if below else None
    state = replace(state, below_need_since_s=since)
    lap_s = 2.0 * math.pi * radius / p.airspeed_mps
    crossing = below and _exit_plan_ok(ctx, approach)
    stuck = below and not crossing and (ctx.t_s - since >= lap_s
                                        or not _exit_ahead(ctx, approach, radius))
    if crossing or stuck:
        why = ('' if crossing else
               ': no point of the next loiter lap meets the need, approach from here')
        return _enter_then(state, ctx, 'final_approach',
                           f'height {ctx.height_m:.0f} m <= {h_need:.0f} m the approach from '
                           f'here needs: leave the loiter{why}', _final_approach)
    lam = 1.0 if p.loiter_direction == 'clockwise' else -1.0
    cn, ce = ctx.mission.loiter_ne_m
    rn, re_ = ctx.pos_ne_m[0] - cn, ctx.pos_ne_m[1] - ce
    d = math.hypot(rn, re_)
    gamma = math.atan2(re_, rn)
    course = gamma + lam * (math.pi / 2.0 + math.atan(p.orbit_gain * (d - radius) / radius))
    psi_d = pl.heading_for_course(course, p.airspeed_mps, ctx.wind_ne_mps)
    ff = lam * ctx.ground_speed_mps / radius * max(0.0, 1.0 - abs(d - radius) / radius)
    turn = _heading_turn(psi_d, ctx.heading_rad, p, ff)
    state = replace(state, status=ctx.status(
        f'loiter r={radius:.0f} m, {ctx.height_m - h_need:.0f} m to burn'))
    return state, _command(ctx.t_s, state, p, turn, 0.0, psi_d, p.brake_sym_max), ()


def _pattern_approach(state: GuidanceState, ctx: _Ctx):
    """The racetrack's final leg (its heading latched) and side; (state, approach, side)."""
    p = ctx.params
    heading = state.pattern_heading_rad
    if heading is None:
        heading = state.approach_heading_rad
    mean = state.wind_mean_ne_mps
    if mean is not None and math.hypot(*mean) > p.calm_wind_mps:
        # into the mean wind; the latched heading is kept through the turbulence's
        # swings of the estimate, not through a wind that has turned (or first converged)
        into = pl.into_wind_heading(mean)
        if abs(pl.wrap_pi(into - heading)) > pt.RELATCH_HEADING_RAD:
            heading, state = into, replace(state, pattern_side=0)   # a new racetrack
    approach = pl.make_approach(ctx.mission, p, heading, ctx.wind_ne_mps)
    side = state.pattern_side
    if side == 0:    # the side the vehicle is on (the loiter direction's if near the line)
        cross = approach.cross_track_m(ctx.pos_ne_m)
        side = ((1 if cross > 0.0 else -1) if abs(cross) > p.turn_radius_m else
                (1 if p.loiter_direction == 'clockwise' else -1))
    return replace(state, pattern_heading_rad=heading, pattern_side=side), approach, side


def _homing_to_pattern(state: GuidanceState, ctx: _Ctx):
    """Home on the upwind end of the racetrack's downwind leg; its final heading is the
    one planned at each step until the racetrack begins (then latched)."""
    p = ctx.params
    state, approach, side = _pattern_approach(replace(state, pattern_heading_rad=None), ctx)
    en, ee = pt.entry_ne_m(approach, p, side)
    dn, de = en - ctx.pos_ne_m[0], ee - ctx.pos_ne_m[1]
    dist = math.hypot(dn, de)
    near_leg = (abs(pt.offset_from_leg_m(approach, p, side, ctx.pos_ne_m)) <= p.turn_radius_m
                and approach.along_to_flare_m(ctx.pos_ne_m)
                >= -pt.ENTRY_UPWIND_TURN_RADII * p.turn_radius_m)
    capture = p.homing_capture_turn_radii * p.turn_radius_m
    if dist <= capture or near_leg:
        where = (f'{dist:.0f} m from the racetrack entry (<= {capture:.0f} m)'
                 if dist <= capture else 'beside the downwind leg')
        return _enter_then(state, ctx, 'energy_management',
                           f'{where}, {ctx.height_m - state.height_needed_m:.0f} m to burn: '
                           f'racetrack, downwind leg on the '
                           f'{"right" if side > 0 else "left"} of the final line', _racetrack)
    state = replace(state, pattern_heading_rad=None)
    course = math.atan2(de, dn)
    psi_d = pl.heading_for_course(course, p.airspeed_mps, ctx.wind_ne_mps)
    turn = _heading_turn(psi_d, ctx.heading_rad, p)
    state = replace(state, status=ctx.status(f'homing, {dist:.0f} m to the racetrack entry'))
    return state, _command(ctx.t_s, state, p, turn, 0.0, psi_d, p.brake_sym_max), ()


def _leg_start_pose(approach: pl.Approach, p: GuidanceParams, side: int):
    """Where the downwind leg begins, heading down it."""
    return pt.entry_ne_m(approach, p, side) + (approach.heading_rad + math.pi,)


def _racetrack(state: GuidanceState, ctx: _Ctx):
    """Energy management on the racetrack: hold the downwind leg until the turn onto the
    final line is due (the height left meets its need), then commit to that turn.  Turned
    away from the leg (after a pass over the target), turn back the racetrack's way."""
    p = ctx.params
    state, approach, side = _pattern_approach(state, ctx)
    if state.pattern_pass:
        return _racetrack_pass(state, ctx, approach)
    if state.loop_left_rad is not None:
        return _racetrack_orbit(state, ctx, side)
    on_leg = pt.on_leg(approach, p, side, ctx.pos_ne_m, ctx.heading_rad)
    if (p.pattern_upwind_pass and _gusty(state, p) and not on_leg
            and approach.along_to_flare_m(ctx.pos_ne_m) > 0.0
            and abs(pl.wrap_pi(ctx.heading_rad - approach.heading_rad))
            <= UPWIND_PASS_HEADING_RAD):
        # the target is ahead: turning back to the downwind leg would carry the vehicle
        # away from it first (and the turn final from there would plan a 360)
        state = replace(state, pattern_pass=True, final_turn_sign=0, status=ctx.status(
            'racetrack: heading up the final line downwind of the target, pass over it'))
        return _racetrack_pass(state, ctx, approach)
    need = pt.turn_final_need(approach, p, side, ctx.plan_pose, ctx.wind_ne_mps)
    min_end = p.final_leg_min_fraction * approach.mission_length_m
    pass_end = p.pattern_leg_max_factor * approach.mission_length_m
    max_end = p.pattern_final_max_factor * approach.mission_length_m
    low = ctx.plan_height_m <= need.height_needed_m
    excess = ctx.plan_height_m - need.height_needed_m
    along_end = need.along_end_m
    state = replace(state, height_needed_m=need.height_needed_m, height_excess_m=excess,
                    final_length_m=max(along_end, 0.0))
    turn_in = None
    downwind = abs(pl.wrap_pi(ctx.heading_rad - approach.heading_rad - math.pi)) <= math.pi / 2
    if low and downwind and along_end >= min_end:
        # low (the turn ends off the line if the leg was not reached: the committed turn
        # tightens, or the intercept takes it from there)
        turn_in = (f'height {ctx.plan_height_m:.0f} m <= {need.height_needed_m:.0f} m the '
                   f'turn and a {along_end:.0f} m final leg need: turn final')
    elif on_leg and along_end >= min_end:       # (on the leg is heading downwind: not low)
        if along_end >= pass_end and ctx.plan_height_m - pt.circuit_height_m(
                approach, p, along_end, ctx.wind_ne_mps) >= pt.turn_final_need(
                approach, p, side, _leg_start_pose(approach, p, side),
                ctx.wind_ne_mps).height_needed_m:
            # a circuit more still leaves what the turn final from the leg's start needs
            turn_in = (f'{excess:.0f} m too high for a {along_end:.0f} m final leg, a '
                       f'racetrack circuit more to burn it: turn in, pass over the target')
        elif along_end >= approach.mission_length_m and pt.orbit_fits(
                approach, p, need, ctx.plan_height_m, ctx.wind_ne_mps):
            # the final leg is long enough: burn the excess in a 360 on the leg (it
            # drifts with the wind, it does not fly the final leg longer)
            state = replace(state, loop_left_rad=2.0 * math.pi,
                            loop_last_heading_rad=ctx.heading_rad)
            return _racetrack_orbit(state, ctx, side)
        elif along_end >= max_end:
            turn_in = (f'{along_end:.0f} m final leg from the turn: the longest, still '
                       f'{excess:.0f} m high: turn final')
    if turn_in is not None:
        if not low and along_end < max_end:
            state = replace(state, pattern_pass=True, final_turn_sign=side,
                            status=ctx.status(turn_in))
            return _racetrack_pass(state, ctx, approach)
        state, ch = _enter(state, 'final_approach', ctx.t_s, turn_in)
        state = replace(state, final_turn_sign=side)
        state, cmd, more = _final_approach(state, ctx)
        return state, cmd, (ch,) + more
    join_need = pt.join_need_m(approach, p, side, ctx.plan_pose, min_end, ctx.wind_ne_mps)
    if not on_leg and ctx.plan_height_m <= join_need and pl.solve_final_length(
            ctx.plan_pose, ctx.plan_height_m, approach, ctx.wind_ne_mps, p).status != 'high':
        return _enter_then(state, ctx, 'final_approach',
                           f'height {ctx.plan_height_m:.0f} m <= {join_need:.0f} m the way '
                           f'onto the downwind leg and the shortest final from it need: '
                           f'intercept the line', _final_approach)
    course = pt.downwind_course_rad(approach, p, side, ctx.pos_ne_m)
    psi_d = pl.heading_for_course(course, p.airspeed_mps, ctx.wind_ne_mps)
    if abs(pl.wrap_pi(psi_d - ctx.heading_rad)) > pt.TURN_BACK_HEADING_RAD:
        turn, what = side * p.plan_turn_rate_radps, 'turning onto the downwind leg'
    else:
        turn, what = _heading_turn(psi_d, ctx.heading_rad, p), 'downwind leg'
    along = approach.along_to_flare_m(ctx.pos_ne_m)
    state = replace(state, status=ctx.status(
        f'racetrack, {what}, {along:.0f} m from the flare point, '
        f'{ctx.plan_height_m - need.height_needed_m:.0f} m above the turn final'))
    return state, _command(ctx.t_s, state, p, turn, 0.0, psi_d, p.brake_sym_max), ()


def _racetrack_orbit(state: GuidanceState, ctx: _Ctx, side: int):
    """A 360 on the downwind leg, turning away from the final line; then the leg again."""
    p = ctx.params
    left = state.loop_left_rad - abs(pl.wrap_pi(ctx.heading_rad - state.loop_last_heading_rad))
    if left <= p.capture_heading_rad:
        return _racetrack(replace(state, loop_left_rad=None, loop_last_heading_rad=None), ctx)
    state = replace(state, loop_left_rad=left, loop_last_heading_rad=ctx.heading_rad,
                    status=ctx.status(f'racetrack, 360 on the downwind leg to burn height, '
                                      f'{math.degrees(left):.0f} deg to go'))
    return state, _command(ctx.t_s, state, p, -side * p.plan_turn_rate_radps, 0.0, None,
                           p.brake_sym_max), ()


def _racetrack_pass(state: GuidanceState, ctx: _Ctx, approach: pl.Approach):
    """The racetrack's leg upwind, along the final line over the target (too high for a
    final from the downwind leg, high enough for another circuit): turn onto it, fly it
    at the steepest glide, and past the upwind end turn back onto the downwind leg.  If
    the brake can take what is left from here, it becomes the final approach."""
    p = ctx.params
    if state.final_turn_sign:
        done = _final_turn(state, ctx, approach)
        if done is not None:
            return done
        state = replace(state, final_turn_sign=0)
    along = approach.along_to_flare_m(ctx.pos_ne_m)
    cross = approach.cross_track_m(ctx.pos_ne_m)
    h_avail = ctx.height_m - ctx.mission.flare_height_m
    if along < -pt.ENTRY_UPWIND_TURN_RADII * p.turn_radius_m:
        return _racetrack(replace(state, pattern_pass=False), ctx)   # round again
    if along > 0.0 and h_avail > 0.0:
        required = along / h_avail
        _, glide_steep = pl.final_glide_brake(required, approach.heading_rad,
                                              ctx.wind_ne_mps, p)
        if p.final_crab and _gusty(state, p):
            # in gusty air the final line's crab takes the excess down to its glide
            glide_steep = min(glide_steep, _crab_glide_min(p, approach, along,
                                                           ctx.wind_ne_mps))
        if required >= glide_steep and abs(cross) <= p.capture_cross_track_turn_radii \
                * p.turn_radius_m:
            state = replace(state, pattern_pass=False, on_final_line=True,
                            final_line_heading_rad=approach.heading_rad, final_length_m=along)
            return _enter_then(state, ctx, 'final_approach',
                               f'passing over the target {along:.0f} m out at {h_avail:.0f} m: '
                               f'within what the brake can steepen, final', _final_line)
        if p.pass_low_intercept and required >= glide_steep:
            # off the line with no height to burn: a pass would fly on braked, the line
            # ahead out of reach (a canopy 550 m off it, 900 m downwind, flew so for
            # 160 s), so the final approach takes it from here
            state = replace(state, pattern_pass=False)
            return _enter_then(state, ctx, 'final_approach',
                               f'passing over the target {along:.0f} m out at {h_avail:.0f} m, '
                               f'{abs(cross):.0f} m off the line, with nothing to burn: '
                               f'intercept the line', _final_approach)
    w_along = (math.cos(approach.heading_rad) * ctx.wind_ne_mps[0]
               + math.sin(approach.heading_rad) * ctx.wind_ne_mps[1])
    brake = pl.s_turn_brake(p, w_along)
    course = approach.heading_rad - math.atan(cross / (p.line_lookahead_turn_radii
                                                      * p.turn_radius_m))
    psi_d = pl.heading_for_course(course, p.airspeed_at(brake), ctx.wind_ne_mps)
    turn = _heading_turn(psi_d, ctx.heading_rad, p)
    state = replace(state, status=ctx.status(
        f'racetrack, pass over the target {h_avail:.0f} m high, {along:.0f} m from the '
        f'flare point: round again'))
    return state, _command(ctx.t_s, state, p, turn, brake, psi_d, p.brake_sym_max), ()


def _choose_path(paths, prev_sign: int, tol_m: float):
    best = paths[0]
    if prev_sign and best.first_turn_sign != prev_sign and best.first_turn_rad > 1e-3:
        for path in paths[1:]:
            if path.first_turn_sign == prev_sign:
                if path.length_m <= best.length_m + tol_m:
                    return path
                break
    return best


def _final_approach(state: GuidanceState, ctx: _Ctx):
    p = ctx.params
    if state.weave_sign or state.weave_return:
        return _weave(state, ctx)
    if not state.on_final_line:
        radius = pl.loiter_radius_m(ctx.mission, p, math.hypot(*ctx.wind_ne_mps))
        approach = pl.make_approach(ctx.mission, p, state.approach_heading_rad, ctx.wind_ne_mps,
                                    loiter_radius=radius)
        sol = pl.resolve_jump(pl.solve_final_length(ctx.plan_pose, ctx.plan_height_m, approach,
                                                    ctx.wind_ne_mps, p),
                              approach, ctx.wind_ne_mps, p)
        along = _on_line(ctx, approach)
        loop_back = (sol.status == 'matched' and along is not None
                     and sol.length_m > along + CAPTURE_LENGTH_TOLERANCE_TURN_RADII
                     * p.turn_radius_m)
        if sol.status == 'low' and along is None:
            # no entry is reachable with the height left: the straightest way to the target
            # is the line itself, so take it from a wider corridor
            along = _on_line(ctx, approach, wide=True)
        if state.final_turn_sign and along is None:
            state, done, along = _fly_committed_turn(state, ctx, approach)
            if done is not None:
                return done
            if along is not None:
                loop_back = False
        if along is not None and not loop_back:
            # on the line: fly it; brake, S-turns and 360s burn what is left to burn.  (A
            # matched plan to an entry behind, a loop back onto a longer leg, is flown
            # instead; other plans to an entry behind would put the loop off, step after
            # step, in a receding horizon.)
            state = replace(state, on_final_line=True,
                            final_line_heading_rad=approach.heading_rad,
                            final_length_m=along)
            return _final_line(state, ctx)
        return _intercept(state, ctx, approach, sol)
    return _final_line(state, ctx)


def _intercept(state: GuidanceState, ctx: _Ctx, approach: pl.Approach, sol: pl.LegSolution):
    """Receding-horizon Dubins path (air mass) to the entry of a final leg whose length
    matches the height left (``sol``)."""
    p = ctx.params
    radius = pl.loiter_radius_m(ctx.mission, p, math.hypot(*ctx.wind_ne_mps))
    if sol.status == 'high' and sol.residual_m > (RETURN_TO_LOITER_LAP_FRACTION
                                                  * 2.0 * math.pi * radius):
        return _enter_then(state, ctx, 'energy_management',
                           f'too high for the approach ({sol.residual_m:.0f} m of path to '
                           f'spare at the longest final leg): back to the loiter',
                           _energy_management)
    if p.low_direct and sol.status == 'low':
        # no entry within reach: straight at the flare point.  (The Dubins path chases an
        # entry that drifts upwind in the air mass; a cargo canopy 600 m off the line
        # flew on parallel to it to the ground.)
        dn = approach.flare_point_ne_m[0] - ctx.pos_ne_m[0]
        de = approach.flare_point_ne_m[1] - ctx.pos_ne_m[1]
        psi_d = pl.heading_for_course(math.atan2(de, dn), p.airspeed_mps, ctx.wind_ne_mps)
        state = replace(state, final_length_m=sol.length_m, status=ctx.status(
            f'intercept, low: straight at the flare point, {math.hypot(dn, de):.0f} m'))
        return state, _command(ctx.t_s, state, p, _heading_turn(psi_d, ctx.heading_rad, p),
                               0.0, psi_d, p.brake_sym_max), ()
    if sol.status == 'matched':
        t_pre = pl.pre_final_time_s(ctx.plan_height_m, approach, sol.length_m, p)
    else:   # aim where the entry is when the shortest path gets there
        _, t_pre = pl.height_needed_m(ctx.plan_pose, approach, sol.length_m, ctx.wind_ne_mps, p)
    paths = pl.entry_paths(ctx.plan_pose, approach, sol.length_m, max(0.0, t_pre),
                           ctx.wind_ne_mps, p)
    path = _choose_path(paths, state.first_turn_sign,
                        DUBINS_DIRECTION_HYSTERESIS_TURN_RADII * p.turn_radius_m)
    sign, angle = path.first_turn_sign, path.first_turn_rad
    turn = sign * min(p.plan_turn_rate_radps, p.heading_gain_per_s * angle)
    last = path.signs[2]
    if (p.commit_final_turn and last != 0 and path.signs[1] == 0
            and path.params[1] * path.radius_m <= FINAL_TURN_STRAIGHT_TURN_RADII
            * p.turn_radius_m and (path.signs[0] == last or path.params[0] < 1e-3)
            and sol.status in ('matched', 'jump', 'jump_long', 'low')
            and path.params[0] + path.params[2] <= FINAL_TURN_MAX_RAD):
        # the straight before the turn onto the line is used up: fly that turn through
        # (its rate shaped so it ends on the line), not a re-planned path whose shortest
        # word flips at the tangency
        state = replace(state, final_turn_sign=last)
        done = _final_turn(state, ctx, approach)
        if done is not None:
            return done
        state = replace(state, final_turn_sign=0)
    psi_d = ctx.plan_pose[2] + sign * angle
    h_need = (approach.flare_height_m + approach.final_height_m(sol.length_m)
              + p.sink_rate_mps * path.length_m / p.airspeed_mps + p.arrival_height_margin_m
              + ctx.height_m - ctx.plan_height_m)
    state = replace(state, final_length_m=sol.length_m,
                    first_turn_sign=sign if angle > 1e-3 else state.first_turn_sign,
                    height_needed_m=h_need, height_excess_m=ctx.height_m - h_need,
                    status=ctx.status(f'intercept ({path.word}), final leg '
                                      f'{sol.length_m:.0f} m, {sol.status}'))
    return state, _command(ctx.t_s, state, p, turn, 0.0, psi_d, p.brake_sym_max), ()


def _final_turn(state: GuidanceState, ctx: _Ctx, approach: pl.Approach):
    """The committed turn (sign ``state.final_turn_sign``) onto the final line: the turn
    rate whose circle (from the pose ``turn_lag_s`` ahead) ends tangent to the line,
    within the turn-rate cap; None once the heading is within the capture angle (or the
    turn can no longer end near the line): then the line is captured or the path
    re-planned."""
    p = ctx.params
    sgn = state.final_turn_sign
    pn, pe, psi = ctx.plan_pose
    if state.air_course_rad is not None and state.turn_rate_est_radps is not None:
        # the heading of the air-relative velocity (the payload's yaw, which the IMU
        # measures, lags and swings about it in a turn)
        psi = state.air_course_rad + state.turn_rate_est_radps * p.turn_lag_s
    eps = pl.wrap_pi(psi - approach.heading_rad)
    cross = approach.cross_track_m((pn, pe))
    if abs(pl.wrap_pi(ctx.heading_rad - approach.heading_rad)) <= p.capture_heading_rad \
            or abs(eps) <= p.capture_heading_rad:
        return None
    if abs(cross) > FINAL_TURN_RELEASE_TURN_RADII * p.turn_radius_m + 2.0 * p.turn_radius_m:
        return None
    v = p.airspeed_mps
    cap = p.turn_rate_cap_radps
    denom = 1.0 - math.cos(eps)
    rho = sgn * cross / denom if denom > 1e-6 else -1.0
    if rho <= 0.0:
        rate = cap                                 # already across: as tight as it may
    else:
        rate = _clamp(v / rho, p.plan_turn_rate_radps, cap)
    turn = sgn * rate
    psi_d = approach.heading_rad
    state = replace(state, status=ctx.status(
        f'turn onto the final line, {math.degrees(abs(eps)):.0f} deg to go, '
        f'radius {v / rate:.0f} m'))
    return state, _command(ctx.t_s, state, p, turn, 0.0, psi_d, p.brake_sym_max), ()


def _fly_committed_turn(state: GuidanceState, ctx: _Ctx, approach: pl.Approach):
    """(state, step result, None) while the committed turn onto the line lasts; once it
    is through, (state without the commitment, None, the distance to the flare point if
    the wide corridor captures the line, else None)."""
    done = _final_turn(state, ctx, approach)
    if done is not None:
        return state, done, None
    # the turn is through at the pose ahead: its rate is still dying out
    return (replace(state, final_turn_sign=0), None,
            _on_line(ctx, approach, wide=True, heading_factor=2.0))


def _loop_better(p: GuidanceParams, required: float, along_m: float, h_avail_m: float,
                 w_along_mps: float, glide_0: float) -> bool:
    """Would a 360 now leave a smaller predicted miss than S-turns (``s_turn_glide``)?  A
    360 at the planned turn rate burns its duration of sink and drifts back with the wind."""
    glide_s = pl.s_turn_glide(p, w_along_mps, S_TURN_PLANNING_ANGLE_FRACTION
                              * p.s_turn_max_angle_rad)
    if required >= glide_s / p.s_turn_trigger_ratio:
        return False                           # S-turns (or the brake) can absorb it
    miss_s_turns = (glide_s - required) * h_avail_m
    t_loop = 2.0 * math.pi / p.plan_turn_rate_radps
    h_after = h_avail_m - p.sink_at(p.final_brake_sym_nominal) * t_loop
    if h_after <= 0.0:
        return False
    required_after = (along_m - w_along_mps * t_loop) / h_after
    miss_loop = (max(0.0, required_after - glide_0) + max(0.0, glide_s - required_after)) \
        * h_after
    return miss_loop < miss_s_turns


def _glide_trim(state: GuidanceState, ctx: _Ctx, required: float, brake_ff: float,
                line_heading: float) -> float:
    """Integral of (measured ground glide along the line - required glide): the brake the
    feedforward (wind estimate + brake model) misses.  Frozen while the sum saturates."""
    p = ctx.params
    trim = state.brake_trim
    dt = ctx.t_s - state.t_last_s
    if required <= 0.0 or ctx.v_down_mps < MIN_SINK_FOR_GLIDE_MPS or dt <= 0.0:
        return trim
    un, ue = math.cos(line_heading), math.sin(line_heading)
    glide_now = (un * ctx.ground_vel_ne_mps[0] + ue * ctx.ground_vel_ne_mps[1]) / ctx.v_down_mps
    err = glide_now - required          # > 0: flatter than needed, more brake
    total = brake_ff + trim
    err *= pl.brake_glide_sign(line_heading, ctx.wind_ne_mps, p)   # > 0: more brake
    if (err > 0.0 and total >= p.brake_sym_max) or (err < 0.0 and total <= 0.0):
        return trim
    return _clamp(trim + p.glide_trim_gain * err * dt, -p.brake_sym_max, p.brake_sym_max)


def _final_line(state: GuidanceState, ctx: _Ctx):
    """Track the final line into the wind; symmetric brake sets the glide slope to the
    flare point; S-turns when even ``brake_sym_max`` leaves the vehicle far too high, a
    360 turn when even the widest S-turns would (and there is room)."""
    p = ctx.params
    line_heading = state.final_line_heading_rad
    if state.loop_left_rad is not None:     # a 360 in progress
        left = state.loop_left_rad - abs(pl.wrap_pi(ctx.heading_rad - state.loop_last_heading_rad))
        if left > p.capture_heading_rad:
            state = replace(state, loop_left_rad=left, loop_last_heading_rad=ctx.heading_rad,
                            status=ctx.status(f'final line, 360 turn to burn height, '
                                              f'{math.degrees(left):.0f} deg to go'))
            return state, _command(ctx.t_s, state, p, p.plan_turn_rate_radps,
                                   p.final_brake_sym_nominal, None, p.brake_sym_max), ()
        state = replace(state, loop_left_rad=None, loop_last_heading_rad=None)
    brake_now = state.command.brake_sym
    approach = pl.make_approach(ctx.mission, p, line_heading, ctx.wind_ne_mps,
                                brake_final=brake_now)
    along = approach.along_to_flare_m(ctx.pos_ne_m)
    cross = approach.cross_track_m(ctx.pos_ne_m)
    h_avail = ctx.height_m - ctx.mission.flare_height_m
    r = p.turn_radius_m
    if along < -r and h_avail > p.sink_rate_mps * math.pi * r / p.airspeed_mps:
        # past the flare point with the height for a turn back (the line was flown too
        # high: a wind-estimate error, a gust): back to the loiter, re-plan from there
        state = replace(state, final_line_heading_rad=None, final_length_m=None,
                        pattern_heading_rad=None, pattern_pass=False)
        again = 'round the racetrack again' if p.terminal_pattern else 'back to the loiter'
        return _enter_then(state, ctx, 'energy_management',
                           f'{-along:.0f} m past the flare point, {h_avail:.0f} m high: '
                           f'{again}', _energy_management)
    if along <= 0.0 or h_avail <= 0.0:
        required, brake, glide_max = 0.0, p.brake_sym_max, 0.0
    else:
        required = along / h_avail
        brake, glide_max = pl.final_glide_brake(required, line_heading, ctx.wind_ne_mps, p)
    w_along = (math.cos(line_heading) * ctx.wind_ne_mps[0]
               + math.sin(line_heading) * ctx.wind_ne_mps[1])
    if p.final_crab and _gusty(state, p):
        state, turn, brake, psi_d, status = _crab(state, ctx, line_heading, along, cross,
                                                  h_avail, required, brake)
        return _final_line_out(state, ctx, line_heading, along, turn, brake, psi_d, status)
    close = along <= (p.s_turn_min_distance_turn_radii + p.s_turn_room_turn_radii) * r
    if (p.final_crab and p.crab_when_close and close and required > 0.0
            and math.hypot(*ctx.wind_ne_mps) <= p.calm_wind_mps
            and (state.close_crab or (state.s_turn_sign == 0
                                      and glide_max > p.s_turn_trigger_ratio * required))):
        # calm, too high and too close for S-turns: the crab to the end, its last
        # stretch only what lines the vehicle up (no wind to land into)
        calm_ctx = replace(ctx, params=replace(p, crab_straight_s=p.crab_calm_straight_s))
        state, turn, brake, psi_d, status = _crab(replace(state, close_crab=True), calm_ctx,
                                                  line_heading, along, cross, h_avail,
                                                  required, brake)
        return _final_line_out(state, ctx, line_heading, along, turn, brake, psi_d, status)
    if not p.terminal_pattern and required > 0.0 and along > p.loop_min_distance_turn_radii * r and \
            _loop_better(p, required, along, h_avail, w_along, glide_0=pl.ground_speed_along(
                p.airspeed_mps, ctx.wind_ne_mps, line_heading) / p.sink_rate_mps):
        # even the widest S-turns leave it far too high: a 360 (drifting back downwind)
        state = replace(state, loop_left_rad=2.0 * math.pi, loop_last_heading_rad=ctx.heading_rad,
                        s_turn_sign=0,
                        status=ctx.status(f'final line, glide {required:.2f} needed: 360 turn'))
        return state, _command(ctx.t_s, state, p, p.plan_turn_rate_radps,
                               p.final_brake_sym_nominal, None, p.brake_sym_max), ()
    s_sign = state.s_turn_sign
    # S-turns (when the brake is not enough) aim to burn the excess down to the nominal
    # slope at ``d_cut`` from the flare point; the last stretch is flown on the line
    d_cut = p.s_turn_min_distance_turn_radii * r
    glide_nom = (pl.ground_speed_along(p.airspeed_at(p.final_brake_sym_nominal),
                                       ctx.wind_ne_mps, line_heading)
                 / p.sink_at(p.final_brake_sym_nominal))
    h_s = h_avail - d_cut / glide_nom if glide_nom > 0.0 else 0.0
    required_s = (along - d_cut) / h_s if along > d_cut and h_s > 0.0 else float('inf')
    # a new S-turn only with room for a reversal and the way back before d_cut
    room = along > d_cut + (p.s_turn_room_turn_radii * r if s_sign == 0 else 0.0)
    far_too_high = required > 0.0 and room and (
        glide_max > p.s_turn_trigger_ratio * required or (s_sign != 0 and glide_max > required))
    # S-turns done but on a leg back toward the line: finish the leg across the line
    finishing = s_sign != 0 and not far_too_high and s_sign * cross < 0.0
    if far_too_high or finishing:
        b_max = pl.s_turn_brake(p, w_along)
        alpha = pl.s_turn_angle_rad(p, min(required_s, glide_max), w_along)
        s_sign = s_sign or 1
        if not far_too_high:
            # the leg back needs an angle that reaches the line: the energy angle is ~0 once
            # nothing is left to burn, which would fly on parallel to the line, off it
            alpha = max(alpha, math.atan(abs(cross) / (p.line_lookahead_turn_radii * r)))
        # reverse where the turn will end the leg at the corridor's half-width
        if far_too_high and s_sign * cross >= (p.s_turn_half_width_turn_radii * r
                                               - r * (1.0 - math.cos(alpha))):
            s_sign = -s_sign
        psi_d, brake = line_heading + s_sign * alpha, b_max
        turn = _heading_turn(psi_d, ctx.heading_rad, p)
        status = (f'final line, S-turns {math.degrees(alpha):.0f} deg' if far_too_high
                  else 'final line, last S-turn leg back to the line')
    else:
        s_sign = 0
        if (p.weave_final and math.hypot(*ctx.wind_ne_mps) <= p.weave_max_wind_mps
                and required > 0.0 and glide_max > p.s_turn_trigger_ratio * required
                and along > (p.weave_final_turn_radii + p.weave_room_turn_radii) * r
                and _weave_may_start(ctx, line_heading, cross)):
            side = _weave_side(ctx, line_heading, cross)
            excess = (_weave_residual_m(ctx, line_heading)
                      - _brake_burn_path_m(ctx, line_heading, along, glide_max))
            if excess > _weave_trigger_path_m(p):
                state = replace(state, on_final_line=False, weave_sign=side, weave_return=False,
                                s_turn_sign=0, brake_trim=0.0)
                return _weave(state, ctx)
        state, turn, brake, psi_d, status = _track_line(
            state, ctx, line_heading, cross, required, brake, ctx.wind_ne_mps,
            p.line_lookahead_turn_radii * r)
    return _final_line_out(replace(state, s_turn_sign=s_sign), ctx, line_heading, along,
                           turn, brake, psi_d, status)


def _track_line(state: GuidanceState, ctx: _Ctx, line_heading: float, cross: float,
                required: float, brake: float, wind_ne, lookahead_m: float):
    """Fly the final line: the brake plus its measured-glide trim, the cross-track law
    (course offset atan(cross / lookahead)).  Returns (state, turn, brake, psi_d, status)."""
    p = ctx.params
    trim = _glide_trim(state, ctx, required, brake, line_heading)
    brake = _clamp(brake + trim, 0.0, p.brake_sym_max)
    state = replace(state, brake_trim=trim)
    course = line_heading - math.atan(cross / lookahead_m)
    psi_d = pl.heading_for_course(course, p.airspeed_at(brake), wind_ne)
    if p.line_course_feedback and ctx.ground_speed_mps > MIN_COURSE_SPEED_MPS:
        # steer the measured ground track onto the course: no cross-track bias from
        # an error of the wind estimate
        course_now = math.atan2(ctx.ground_vel_ne_mps[1], ctx.ground_vel_ne_mps[0])
        turn = p.heading_gain_per_s * pl.wrap_pi(course - course_now)
    else:
        turn = _heading_turn(psi_d, ctx.heading_rad, p)
    status = f'final line, glide {required:.2f} needed, brake {brake:.2f}'
    return state, turn, brake, psi_d, status


def _final_line_out(state: GuidanceState, ctx: _Ctx, line_heading: float, along: float,
                    turn: float, brake: float, psi_d: float | None, status: str):
    """The final line's command, with the height it needs at the brakes-off glide."""
    p = ctx.params
    glide_0 = pl.ground_speed_along(p.airspeed_mps, ctx.wind_ne_mps, line_heading) / p.sink_rate_mps
    h_need = ctx.mission.flare_height_m + (max(along, 0.0) / glide_0 if glide_0 > 0 else 0.0)
    state = replace(state, final_length_m=max(along, 0.0),
                    height_needed_m=h_need, height_excess_m=ctx.height_m - h_need,
                    status=ctx.status(status))
    return state, _command(ctx.t_s, state, p, turn, brake, psi_d, p.brake_sym_max), ()


def _crab_glide(p: GuidanceParams, brake: float, offset_rad: float, half_width_m: float,
                w_along_mps: float) -> float:
    """Mean ground glide ratio along the line [m/m] crabbing at a heading offset of
    +-``offset_rad`` from the line across a corridor ``2 half_width_m`` wide: legs at the
    offset, reversals through twice it at the planned turn rate (in the air mass)."""
    v = p.airspeed_at(brake)
    sink = p.sink_at(brake)
    if offset_rad <= 1e-6 or half_width_m <= 0.0:
        return (v + w_along_mps) / sink
    rate = p.plan_turn_rate_radps
    t_leg = 2.0 * half_width_m / (v * math.sin(offset_rad))
    t_rev = 2.0 * offset_rad / rate
    air_along = v * math.cos(offset_rad) * t_leg + 2.0 * v * math.sin(offset_rad) / rate
    return (air_along / (t_leg + t_rev) + w_along_mps) / sink


def _crab_wind(state: GuidanceState, ctx: _Ctx):
    """The wind and sink rate the crab law solves with: ground velocity minus the
    modelled air velocity along the heading, and the vertical speed, low-passed over
    ``crab_wind_time_s`` (the wind filter follows the shear and the gusts near the ground
    too slowly for the last stretch; one sample of the vertical speed swings by metres
    per second).  Starts from the wind estimate and the adapted sink rate.
    (state, wind NE [m/s], sink [m/s])."""
    p = ctx.params
    prev, t_prev = state.crab_wind_ne_mps, state.crab_wind_t_s
    prev_sink = state.crab_sink_mps
    if (prev is None or prev_sink is None or t_prev is None
            or not 0.0 <= ctx.t_s - t_prev <= CRAB_WIND_STALE_S):
        prev, prev_sink = ctx.wind_ne_mps, p.sink_at(state.command.brake_sym)
        a = 0.0
    else:
        a = min(1.0, (ctx.t_s - t_prev) / p.crab_wind_time_s)
    va = p.airspeed_at(state.command.brake_sym)
    meas = (ctx.ground_vel_ne_mps[0] - va * math.cos(ctx.heading_rad),
            ctx.ground_vel_ne_mps[1] - va * math.sin(ctx.heading_rad))
    wind = (prev[0] + a * (meas[0] - prev[0]), prev[1] + a * (meas[1] - prev[1]))
    sink = prev_sink + a * (ctx.v_down_mps - prev_sink)
    return replace(state, crab_wind_ne_mps=wind, crab_sink_mps=sink,
                   crab_wind_t_s=ctx.t_s), wind, sink


def _crab_glide_min(p: GuidanceParams, approach: pl.Approach, along_m: float,
                    wind_ne) -> float:
    """The flattest-burning glide along the line [m/m] the crab is counted on for, from
    ``along_m`` before the flare point: ``CRAB_PLAN_ANGLE_FRACTION`` of the largest
    offset, in the corridor it would fly."""
    un, ue = approach.unit_ne
    w_along = un * wind_ne[0] + ue * wind_ne[1]
    half_width = max(min(p.crab_half_width_turn_radii * p.turn_radius_m,
                         CRAB_CORRIDOR_SLOPE * along_m), CRAB_MIN_HALF_WIDTH_M)
    return _crab_glide(p, pl.s_turn_brake(p, w_along),
                       CRAB_PLAN_ANGLE_FRACTION * p.s_turn_max_angle_rad, half_width, w_along)


def _crab_reserve_m(state: GuidanceState, p: GuidanceParams, t_go_s: float) -> float:
    """Height [m] the crab keeps in hand above the start of the last stretch:
    ``crab_reserve_sigmas`` of what vertical gusts of the measured sigma, correlated
    over ``crab_reserve_time_s``, take in the time left before it (a random walk:
    sigma sqrt(2 tau t)).  Short is not made up, high the crab still burns; nothing
    is kept by the time the stretch begins."""
    if p.crab_reserve_sigmas <= 0.0 or state.sink_var_m2ps2 is None:
        return 0.0
    t = max(0.0, t_go_s - p.crab_straight_s)
    return (p.crab_reserve_sigmas * math.sqrt(state.sink_var_m2ps2)
            * math.sqrt(2.0 * p.crab_reserve_time_s * t))


def _gusty(state: GuidanceState, p: GuidanceParams, min_sigma_mps: float | None = None) -> bool:
    """Is the measured sigma of the vertical speed at least ``min_sigma_mps`` (default
    ``crab_min_gust_sigma_mps``)?"""
    gate = p.crab_min_gust_sigma_mps if min_sigma_mps is None else min_sigma_mps
    return state.sink_var_m2ps2 is not None and math.sqrt(state.sink_var_m2ps2) >= gate


def _crab(state: GuidanceState, ctx: _Ctx, line_heading: float, along: float, cross: float,
          h_avail: float, required: float, brake: float):
    """The final line with ``final_crab`` in gusty air: where the brake alone leaves the
    vehicle too high, crab either side of the line at the heading offset whose mean glide
    along it (``_crab_glide``, reversals included) is the glide to the start of the last
    ``crab_straight_s`` (flown on the line at the nominal brake, authority both ways).
    Re-solved every step on the fast wind of ``_crab_wind``: no plan to a cut-off
    distance (whose slope is singular near it), a gust is answered on the next step.
    The corridor narrows with the distance left; the largest offset is what the planned
    turn rate can take back before that last stretch, so the touchdown is on the line and
    into the wind.  Below the brake's steepest glide: the brake (with its measured-glide
    trim) on the line.
    Returns (state, turn, brake, psi_d, status)."""
    p = ctx.params
    r = p.turn_radius_m
    state, wind, sink_fast = _crab_wind(state, ctx)
    un, ue = math.cos(line_heading), math.sin(line_heading)
    w_along = un * wind[0] + ue * wind[1]
    _, glide_steep = pl.final_glide_brake(max(required, 0.0), line_heading, wind, p)
    # the largest offset: one the vehicle can still turn back from (at the planned rate,
    # out and back) before the last ``crab_straight_s``, timed at the fast sink (an
    # updraft near the ground leaves more time, and crabbing is what burns it)
    sink_now = max(sink_fast, 0.5 * p.sink_at(state.command.brake_sym))
    t_go = h_avail / sink_now
    angle_max = min(p.s_turn_max_angle_rad,
                    0.5 * p.plan_turn_rate_radps * max(0.0, t_go - p.crab_straight_s))
    # aim at the start of the last stretch, sinking as now (a negative glide: the start is
    # behind, and into a wind stronger than the crab's along-line airspeed it drifts back)
    b_nom = p.final_brake_sym_nominal
    d_straight = (pl.ground_speed_along(p.airspeed_at(b_nom), wind, line_heading)
                  * p.crab_straight_s)
    h_straight = sink_now * p.crab_straight_s
    h_kept = h_straight + _crab_reserve_m(state, p, t_go)   # the stretch and the reserve
    if h_avail > h_kept:
        required_crab = (along - d_straight) / (h_avail - h_kept)
    else:
        required_crab = float('inf')
    if required_crab < glide_steep and angle_max > 0.0:
        required = required_crab
        b = pl.s_turn_brake(p, w_along)
        half_width = max(min(p.crab_half_width_turn_radii * r,
                             CRAB_CORRIDOR_SLOPE * max(along, d_straight)),
                         CRAB_MIN_HALF_WIDTH_M)
        if (p.crab_width_time_fraction > 0.0
                and _crab_glide(p, b, angle_max, half_width, w_along) > required):
            # too high even at the widest offset, with time to spare: wider, so fewer
            # reversals (each gains upwind)
            half_width = max(half_width, min(
                p.crab_max_half_width_turn_radii * r,
                p.crab_width_time_fraction * p.airspeed_at(b)
                * max(0.0, t_go - p.crab_straight_s)))
        lo, hi = 0.0, angle_max
        if _crab_glide(p, b, hi, half_width, w_along) >= required:
            lo = hi
        else:
            for _ in range(24):
                mid = 0.5 * (lo + hi)
                if _crab_glide(p, b, mid, half_width, w_along) > required:
                    lo = mid
                else:
                    hi = mid
        angle = lo
        side = state.s_turn_sign or (1 if cross <= 0.0 else -1)
        # reverse where the turn will end the leg at the half-width (the turn's own
        # excursion taken off, but never below half of it: no reversal every step)
        if side * cross >= max(half_width - r * (1.0 - math.cos(angle)), 0.5 * half_width):
            side = -side
        psi_line = pl.heading_for_course(line_heading, p.airspeed_at(b), wind)
        psi_d = psi_line + side * angle
        state = replace(state, s_turn_sign=side)
        return (state, _heading_turn(psi_d, ctx.heading_rad, p), b, psi_d,
                f'final line, crab {math.degrees(angle):.0f} deg '
                f'{"right" if side > 0 else "left"}, glide {required:.2f} needed')
    if required > 0.0:
        brake, _ = pl.final_glide_brake(required, line_heading, wind, p)
    # the lookahead shrinks with the distance left: the line is regained before the flare
    lookahead = max(min(p.line_lookahead_turn_radii * r, along), CRAB_MIN_LOOKAHEAD_M)
    return _track_line(replace(state, s_turn_sign=0), ctx, line_heading, cross, required,
                       brake, wind, lookahead)


# --- drift-down: homing in the air mass when the wind is near the airspeed -------------------

def _drift_down_due(state: GuidanceState, ctx: _Ctx) -> bool:
    """Is (or stays) the drift-down approach flown?  Once engaged it is kept to the flare;
    it engages in gusty air (``drift_down_min_gust_sigma_mps``, below the crab's gate:
    light turbulence counts, smooth air does not, where the pattern lands nearer) on a
    converged wind whose ``wind_mean_time_s`` low-pass is at
    least ``drift_down_wind_ratio`` of the airspeed (the wind a drop descends in, not a
    gust of it: gpdas, 15.7 m/s in a 7 m/s wind, latched it in a gust and flew it 680 m
    off)."""
    p = ctx.params
    if p.drift_down_wind_ratio <= 0.0 or state.phase not in (
            'homing', 'energy_management', 'final_approach'):
        return False
    if state.drift_down:
        return True
    mean = state.wind_mean_ne_mps or ctx.wind_ne_mps
    return (not ctx.wind_note and _gusty(state, p, p.drift_down_min_gust_sigma_mps)
            and math.hypot(*mean) >= p.drift_down_wind_ratio * p.airspeed_mps)


def _gust_weight(tau_s: float, t_s: float) -> float:
    """Mean over the next ``t_s`` of a gust decaying as exp(-t / tau_s), per unit gust."""
    if t_s <= 1e-6:
        return 1.0
    return tau_s / t_s * (1.0 - math.exp(-t_s / tau_s))


def _margin_scale(state: GuidanceState, p: GuidanceParams) -> float:
    """The share of the drift-down's upwind margins kept: the measured sigma of the
    vertical speed over ``drift_down_margin_ref_sigma_mps``, at most 1 (the margins are
    sized for the turbulence of that sigma; lighter air pushes back less); 1 when off."""
    ref = p.drift_down_margin_ref_sigma_mps
    if ref <= 0.0 or state.sink_var_m2ps2 is None:
        return 1.0
    return min(1.0, math.sqrt(state.sink_var_m2ps2) / ref)


def _drift_down(state: GuidanceState, ctx: _Ctx):
    """One step of the drift-down approach (``drift_down``): hold station where the last
    ``drift_down_final_s`` into the wind start (phase ``energy_management``), then fly
    them (``final_approach``, entered with the time to go, the height and the predicted
    miss in its reason; an updraft that gives back more time returns to the hold); on
    the fast wind and sink of the crab weighed against their means over the time left;
    brakes off (the most airspeed into the wind)."""
    p = ctx.params
    changes = []
    state, wind_fast, sink_fast = _crab_wind(state, ctx)
    mean = state.wind_mean_ne_mps or wind_fast
    # the mean sink: the vertical speed low-passed over drift_down_sink_time_s (the
    # adapted sink follows the gusts too closely to be extrapolated over minutes)
    sink_mean = state.drift_sink_mps
    dt = ctx.t_s - state.t_last_s
    if sink_mean is None:
        sink_mean = p.sink_rate_mps
    elif dt > 0.0 and math.isfinite(ctx.v_down_mps):
        a = 1.0 - math.exp(-dt / p.drift_down_sink_time_s)
        sink_mean += a * (ctx.v_down_mps - sink_mean)
    sink_mean = max(sink_mean, 0.5 * p.sink_rate_mps)
    state = replace(state, drift_sink_mps=sink_mean)
    h_avail = max(ctx.height_m - ctx.mission.flare_height_m, 0.0)
    # a gust is expected to decay over the gust time: the mean over the time left
    # weighs the fast measurement by g(t_go) and the slow mean by 1 - g
    t_go = h_avail / sink_mean
    for _ in range(2):
        g = _gust_weight(p.drift_down_gust_time_s, t_go)
        sink = max(sink_mean + g * (sink_fast - sink_mean), 0.5 * sink_mean)
        t_go = h_avail / sink
    g = _gust_weight(p.drift_down_gust_time_s, t_go)
    forecast = ctx.mission.wind_forecast() if p.drift_down_use_forecast else None
    if forecast is None:
        wind = (mean[0] + g * (wind_fast[0] - mean[0]), mean[1] + g * (wind_fast[1] - mean[1]))
    else:
        # the mean of the heights still to come is the forecast's; the gust is what the
        # measurement departs from the forecast here
        mean = forecast.mean_between(ctx.mission.flare_height_m, max(ctx.height_m, 0.0))
        here = forecast.at(max(ctx.height_m, 0.0))
        wind = (mean[0] + g * (wind_fast[0] - here[0]), mean[1] + g * (wind_fast[1] - here[1]))
    va = p.airspeed_mps
    upwind = (math.atan2(-mean[1], -mean[0]) if math.hypot(*mean) > p.calm_wind_mps
              else ctx.heading_rad)
    # the flare is flown on from where it starts: aim that far short of the target
    t_flare = ctx.mission.flare_height_m / p.sink_rate_mps
    aim = dd.station_ne_m(ctx.mission.target_ne_m, wind, va, upwind, t_flare)
    margin_scale = _margin_scale(state, p)

    def final_heading():
        # the bias shrinks to nothing at touchdown: upwind in hand until the end
        b = margin_scale * p.drift_down_final_bias_m * min(1.0, t_go / p.drift_down_final_s)
        aim_now = (aim[0] + b * math.cos(upwind), aim[1] + b * math.sin(upwind))
        cone = dd.landing_cone_rad(math.hypot(*wind), va, p.drift_down_final_ground_speed_ratio,
                                   p.drift_down_final_cone_rad)
        return dd.final_heading_rad(ctx.pos_ne_m, aim_now, wind, va, t_go, upwind, cone)

    holding = t_go > p.drift_down_final_s
    window_s = max(p.drift_down_final_s, p.drift_down_final_early_s)
    early = None
    if holding and t_go <= p.drift_down_final_early_s:
        # the final may begin early where it already predicts a landing near the target;
        # begun, it goes on (an updraft beyond the early window returns to the hold)
        early = final_heading()
        holding = (state.phase != 'final_approach'
                   and early[1] > p.drift_down_final_early_miss_m)
    if holding:
        station = dd.station_ne_m(aim, wind, va, upwind, p.drift_down_final_s)
        # kept upwind by what gusts above the airspeed are expected to push it back by
        margin = margin_scale * (
            p.drift_down_upwind_margin_mps * (t_go - p.drift_down_final_s)
            + p.drift_down_final_bias_m)
        station = (station[0] + margin * math.cos(upwind),
                   station[1] + margin * math.sin(upwind))
        side = state.drift_side
        if side == 0:
            side = 1 if pl.wrap_pi(ctx.heading_rad - upwind) >= 0.0 else -1
        d = dd.hold_demand(ctx.pos_ne_m, station, wind, va, upwind, side,
                           p.drift_down_converge_s,
                           p.drift_down_half_width_turn_radii * p.turn_radius_m,
                           p.drift_down_max_offset_rad,
                           # a half turn back into the wind drifts this far downwind
                           (math.hypot(*wind) + va) * (math.pi / p.max_turn_rate_radps
                                                       + p.turn_lag_s))
        psi_d, side = d.heading_rad, d.side
        what = (f'holding station {d.station_error_m:.0f} m off, '
                f'{math.degrees(d.offset_rad):.0f} deg off into the wind')
        if state.phase == 'final_approach':
            # an updraft gave back more time than the final takes: hold again
            state, ch = _enter(state, 'energy_management', ctx.t_s,
                               f'drift-down: {t_go:.0f} s to go again, more than the '
                               f'final\'s {window_s:.0f} s: holding station, '
                               f'{d.station_error_m:.0f} m off')
            changes.append(ch)
    else:
        side = state.drift_side
        psi_d, miss = early if early is not None else final_heading()
        what = f'final into the wind, {miss:.0f} m predicted miss'
        if state.phase == 'energy_management':
            state, ch = _enter(state, 'final_approach', ctx.t_s,
                               f'drift-down: {t_go:.1f} s to go at {ctx.height_m:.0f} m: '
                               f'final into the wind, {miss:.0f} m predicted miss')
            changes.append(ch)
    state = replace(state, drift_side=side,
                    status=ctx.status(f'drift-down, {t_go:.0f} s to go: {what}'))
    turn = _heading_turn(psi_d, ctx.heading_rad, p)
    limit = max(p.turn_rate_limit_radps, p.drift_down_turn_rate_limit_radps)
    return (state, _command(ctx.t_s, state, p, turn, 0.0, psi_d, p.brake_sym_max, limit),
            tuple(changes))


# --- weave: a detour off the final line burns the excess the brake cannot ---------------------

def _weave_params(p: GuidanceParams) -> GuidanceParams:
    """The weave's return is planned with its own (small) arrival margin."""
    return replace(p, arrival_height_margin_m=p.weave_height_margin_m)


def _weave_final_m(p: GuidanceParams) -> float:
    """Length [m] of the last stretch of the final line a weave returns to."""
    return p.weave_final_turn_radii * p.turn_radius_m


def _weave_trigger_path_m(p: GuidanceParams) -> float:
    """``weave_trigger_height_m`` as air path [m] at the brakes-off glide."""
    return p.weave_trigger_height_m * p.glide_ratio


def _brake_burn_path_m(ctx: _Ctx, line_heading: float, along_m: float,
                       glide_steep: float) -> float:
    """Air path [m] (at the brakes-off glide) whose height the brake can burn on the line
    from ``along_m`` to the weave's last stretch, braking from the nominal brake to the
    steepest glide ``glide_steep``: what a weave need not burn."""
    p = ctx.params
    glide_nom = (pl.ground_speed_along(p.airspeed_at(p.final_brake_sym_nominal),
                                       ctx.wind_ne_mps, line_heading)
                 / p.sink_at(p.final_brake_sym_nominal))
    if glide_nom <= 0.0 or glide_steep <= 0.0:
        return 0.0
    stretch = max(0.0, along_m - _weave_final_m(p))
    return stretch * max(0.0, 1.0 / glide_steep - 1.0 / glide_nom) * p.glide_ratio


def _weave_approach(ctx: _Ctx, heading_rad: float) -> pl.Approach:
    return pl.make_approach(ctx.mission, ctx.params, heading_rad, ctx.wind_ne_mps)


def _weave_residual_m(ctx: _Ctx, heading_rad: float) -> float:
    """Air path [m] to spare (> 0: too high) if the vehicle flew, from the pose
    ``turn_lag_s`` ahead, the shortest path onto the final line ``_weave_final_m`` from
    the flare point and then that stretch (``planner.energy_residual_m`` with the weave's
    margin).  Re-evaluated every step from the measured height: the closed loop."""
    p = _weave_params(ctx.params)
    return pl.energy_residual_m(ctx.plan_pose, ctx.plan_height_m,
                                _weave_approach(ctx, heading_rad), _weave_final_m(p),
                                ctx.wind_ne_mps, p)


def _weave_may_start(ctx: _Ctx, line_heading: float, cross_m: float) -> bool:
    """Settled on the line (heading within ``capture_heading_rad``), or still converging
    onto it within twice that (the outward leg then goes on across the line, no turn to
    reverse); not while still heading away from the line after the turn onto it."""
    err = pl.wrap_pi(ctx.heading_rad - line_heading)
    tol = ctx.params.capture_heading_rad
    return abs(err) <= tol or (abs(err) <= 2.0 * tol and err * cross_m < 0.0)


def _weave_side(ctx: _Ctx, line_heading: float, cross_m: float) -> int:
    """Side of the outward leg (+1 right of the line): the side the vehicle heads to (no
    turn to reverse first), else the side it is on, else right."""
    err = pl.wrap_pi(ctx.heading_rad - line_heading)
    if abs(err) > WEAVE_SIDE_HEADING_RAD:
        return 1 if err > 0.0 else -1
    return -1 if cross_m < 0.0 else 1


def _weave_return_flyable(ctx: _Ctx, approach: pl.Approach, residual_m: float) -> bool:
    """Is the return onto the last stretch a path without a loop (at most half a turn
    each way) that the height left allows (``residual_m`` no lower than the return's
    margin below zero: it still reaches the stretch on the slope)?"""
    p = _weave_params(ctx.params)
    if residual_m < -p.weave_height_margin_m * p.glide_ratio:
        return False
    length = _weave_final_m(p)
    t_pre = pl.pre_final_time_s(ctx.plan_height_m, approach, length, p)
    path = pl.entry_paths(ctx.plan_pose, approach, length, max(0.0, t_pre), ctx.wind_ne_mps,
                          p)[0]
    turning = path.params[0] + path.params[2] + (path.params[1] if path.signs[1] else 0.0)
    return turning <= WEAVE_RETURN_MAX_TURN_RAD


def _weave(state: GuidanceState, ctx: _Ctx):
    """Outward leg: course ``weave_angle_rad`` off the final line on side
    ``state.weave_sign`` while the shortest path back onto its last stretch still leaves
    path to spare; then the return, the intercept's receding-horizon Dubins path to that
    entry (final-turn commitment included), until the line is captured."""
    p = ctx.params
    heading = (state.final_line_heading_rad if state.final_line_heading_rad is not None
               else state.approach_heading_rad)
    approach = _weave_approach(ctx, heading)
    residual = _weave_residual_m(ctx, heading)
    un, ue = approach.unit_ne
    w_along = un * ctx.wind_ne_mps[0] + ue * ctx.wind_ne_mps[1]
    if state.weave_sign:
        if residual > 0.0:
            course = heading + state.weave_sign * p.weave_angle_rad
            brake = pl.s_turn_brake(p, w_along)
            psi_d = pl.heading_for_course(course, p.airspeed_at(brake), ctx.wind_ne_mps)
            turn = _heading_turn(psi_d, ctx.heading_rad, p)
            h_excess = residual * p.sink_rate_mps / p.airspeed_mps
            state = replace(state, height_excess_m=h_excess, status=ctx.status(
                f'final approach, weave out {"right" if state.weave_sign > 0 else "left"}, '
                f'{h_excess:.1f} m to burn'))
            return state, _command(ctx.t_s, state, p, turn, brake, psi_d, p.brake_sym_max), ()
        state = replace(state, weave_sign=0, weave_return=True, first_turn_sign=0)
    along = _on_line(ctx, approach)
    if state.final_turn_sign and along is None:
        state, done, along = _fly_committed_turn(state, ctx, approach)
        if done is not None:
            return done
    if along is None and not _weave_return_flyable(ctx, approach, residual):
        # the way back onto the last stretch would take a loop (or more height than is
        # left): the cross-track law is the straightest way back to the line
        along = max(approach.along_to_flare_m(ctx.pos_ne_m), 0.0)
    if along is not None:
        state = replace(state, weave_return=False, on_final_line=True,
                        final_line_heading_rad=approach.heading_rad, final_length_m=along)
        return _final_line(state, ctx)
    sol = pl.LegSolution(_weave_final_m(p), residual, 'matched')
    state, cmd, more = _intercept(state, replace(ctx, params=_weave_params(p)), approach, sol)
    return replace(state, status=state.status.replace('intercept', 'weave back', 1)), cmd, more


def _flare(state: GuidanceState, ctx: _Ctx):
    p = ctx.params
    state = replace(state, status=ctx.status('flare'))
    brake = _flare_brake(state, p, ctx.t_s)
    return state, _command(ctx.t_s, state, p, 0.0, brake, state.flare_heading_rad, 1.0), ()


def _landed(state: GuidanceState, ctx: _Ctx):
    state = replace(state, status='landed')
    return state, _command(ctx.t_s, state, ctx.params, 0.0, 0.0, None, 1.0), ()
