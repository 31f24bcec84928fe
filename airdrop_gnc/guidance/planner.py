"""Energy and path predictions: how much height the approach from here needs.

All pure functions of plain numbers.  Points are (north, east) [m] in the drop-zone
frame; heading radians clockwise from north; ``wind_ne_mps`` is the velocity of the air.

The approach the planner predicts (and the final-approach phase flies):

1. from the current position and heading, the shortest Dubins path, in the air mass
   (steady wind), with turns of radius ``params.turn_radius_m`` at brakes off, to the
   final-leg entry ``E(L) = F - L * u`` with heading ``u`` (the final-leg heading,
   into the wind).  In the air mass the entry moves by ``-wind * t``, so the goal of
   the Dubins path is ``E(L) - wind * t_pre`` for the time ``t_pre`` the path takes;
2. the final leg: ``L`` metres over the ground along ``u`` to the flare point ``F``,
   flown at ``params.final_brake_sym_nominal`` (ground speed = airspeed along the
   track after the crab + wind component);
3. the flare: from ``mission.flare_height_m`` to the ground; the flare point ``F`` is
   the target moved back along ``u`` by the ground distance the flare covers.

Height needed = flare height + sink(b_nom) * L / ground_speed_final + sink * t_pre +
``params.arrival_height_margin_m``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from airdrop_gnc.guidance.dubins import dubins_paths
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.guidance.params import GuidanceParams

MIN_GROUND_SPEED_MPS = 0.3     # guards the final-leg time when the wind nearly stops us
FLARE_INTEGRATION_STEP_S = 0.05
FLARE_MAX_DURATION_S = 60.0
ENTRY_TIME_MIN_STEP_S = 0.5
ENTRY_TIME_MAX_STEPS = 200
ENTRY_TIME_BISECTIONS = 8
BISECTION_ITERATIONS = 22
MATCH_TOLERANCE_M = 1.0        # air path [m]: residual of a matched final-leg length


def wrap_pi(angle_rad: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def unit(heading_rad: float) -> tuple[float, float]:
    return math.cos(heading_rad), math.sin(heading_rad)


def heading_for_course(course_rad: float, airspeed_mps: float,
                       wind_ne_mps: tuple[float, float]) -> float:
    """Heading whose ground track is ``course_rad`` (wind triangle).  If the cross wind
    exceeds the airspeed, the heading that best opposes it."""
    w_cross = -math.sin(course_rad) * wind_ne_mps[0] + math.cos(course_rad) * wind_ne_mps[1]
    ratio = max(-1.0, min(1.0, w_cross / max(airspeed_mps, 1e-6)))
    return course_rad - math.asin(ratio)


def ground_speed_along(airspeed_mps: float, wind_ne_mps: tuple[float, float],
                       heading_of_track_rad: float) -> float:
    """Ground speed [m/s] along a track of that direction, crabbing against the cross wind."""
    un, ue = unit(heading_of_track_rad)
    w_along = un * wind_ne_mps[0] + ue * wind_ne_mps[1]
    w_cross = -ue * wind_ne_mps[0] + un * wind_ne_mps[1]
    if abs(w_cross) >= airspeed_mps:
        return w_along
    return math.sqrt(airspeed_mps ** 2 - w_cross ** 2) + w_along


def into_wind_heading(wind_ne_mps: tuple[float, float]) -> float:
    """Heading toward where the wind comes from."""
    return math.atan2(-wind_ne_mps[1], -wind_ne_mps[0])


def loiter_radius_m(mission: Mission, params: GuidanceParams, wind_speed_mps: float) -> float:
    """The mission's loiter radius, widened so a ground circle needs at most
    ``loiter_turn_fraction`` of the turn-rate cap at the downwind ground speed."""
    rate = params.loiter_turn_fraction * params.turn_rate_cap_radps
    v = params.airspeed_mps
    needed = (v + wind_speed_mps) ** 2 / (v * rate)
    return max(mission.loiter_radius_m, needed)


def flare_distance_m(h_flare_m: float, brake_start: float, params: GuidanceParams,
                     wind_ne_mps: tuple[float, float], heading_rad: float) -> float:
    """Ground distance [m] along ``heading_rad`` covered from the flare height to the
    ground: brake ramped to ``flare_brake_sym`` over ``flare_ramp_s`` through a
    first-order actuator lag ``brake_lag_s``, sink and airspeed from the brake model."""
    if h_flare_m <= 0.0:
        return 0.0
    dt = FLARE_INTEGRATION_STEP_S
    b_cmd0, b_end = brake_start, params.flare_brake_sym
    b = brake_start
    h, x, t = h_flare_m, 0.0, 0.0
    lag = 1.0 - math.exp(-dt / params.brake_lag_s) if params.brake_lag_s > 0 else 1.0
    while h > 0.0 and t < FLARE_MAX_DURATION_S:
        frac = 1.0 if params.flare_ramp_s <= 0 else min(1.0, (t + dt) / params.flare_ramp_s)
        b += (b_cmd0 + (b_end - b_cmd0) * frac - b) * lag
        sink = params.sink_at(b)
        gs = ground_speed_along(params.airspeed_at(b), wind_ne_mps, heading_rad)
        step_t = dt if sink * dt <= h else h / sink
        x += gs * step_t
        h -= sink * step_t
        t += step_t
    return x


@dataclass(frozen=True)
class Approach:
    """The final leg as planned now: heading ``heading_rad`` (into the wind), through the
    target; ``flare_point_ne_m`` is where the flare height should be reached."""

    heading_rad: float
    target_ne_m: tuple[float, float]
    flare_point_ne_m: tuple[float, float]
    flare_distance_m: float
    ground_speed_final_mps: float
    sink_final_mps: float
    nominal_length_m: float      # planned length (the mission's, or longer: loiter clearance)
    mission_length_m: float
    flare_height_m: float

    @property
    def unit_ne(self) -> tuple[float, float]:
        return unit(self.heading_rad)

    def entry_ne_m(self, length_m: float) -> tuple[float, float]:
        un, ue = self.unit_ne
        return (self.flare_point_ne_m[0] - length_m * un,
                self.flare_point_ne_m[1] - length_m * ue)

    def final_time_s(self, length_m: float) -> float:
        return length_m / max(self.ground_speed_final_mps, MIN_GROUND_SPEED_MPS)

    def final_height_m(self, length_m: float) -> float:
        """Height burnt on a final leg of ``length_m`` [m]."""
        return self.sink_final_mps * self.final_time_s(length_m)

    def along_to_flare_m(self, pos_ne_m) -> float:
        """Distance [m] still to fly along the leg to the flare point (negative: past it)."""
        un, ue = self.unit_ne
        return (self.flare_point_ne_m[0] - pos_ne_m[0]) * un + \
            (self.flare_point_ne_m[1] - pos_ne_m[1]) * ue

    def cross_track_m(self, pos_ne_m) -> float:
        """Offset [m] to the right of the final-leg line (through the target)."""
        un, ue = self.unit_ne
        return -(pos_ne_m[0] - self.target_ne_m[0]) * ue + (pos_ne_m[1] - self.target_ne_m[1]) * un


def nominal_final_length_m(mission: Mission, params: GuidanceParams, heading_rad: float,
                           flare_dist_m: float, loiter_radius: float) -> float:
    """The mission's final-leg length, lengthened if needed so the entry lies at least
    ``entry_clearance_turn_radii`` turn radii from the loiter circle.

    From a point of the circle close to the entry, the shortest path to it with the final
    heading jumps between a short wiggle and a full loop as the vehicle moves; with the
    entry clear of the circle the needed height is continuous around the loiter, so
    the loiter is left where the prediction crosses the height left, not at a jump."""
    clearance = params.entry_clearance_turn_radii * params.turn_radius_m
    un, ue = unit(heading_rad)
    tn, te = mission.target_ne_m
    cn, ce = mission.loiter_ne_m
    length = mission.final_approach_length_m
    step = max(1.0, 0.05 * clearance)
    for _ in range(2000):
        en = tn - (flare_dist_m + length) * un
        ee = te - (flare_dist_m + length) * ue
        if abs(math.hypot(en - cn, ee - ce) - loiter_radius) >= clearance:
            return length
        length += step
    return length


def make_approach(mission: Mission, params: GuidanceParams, heading_rad: float,
                  wind_ne_mps: tuple[float, float], brake_final: float | None = None,
                  loiter_radius: float | None = None) -> Approach:
    """The final leg for ``mission`` with heading ``heading_rad`` in ``wind_ne_mps``
    (``loiter_radius``: lengthen the nominal leg to clear that loiter circle)."""
    b_nom = params.final_brake_sym_nominal if brake_final is None else brake_final
    d_fl = flare_distance_m(mission.flare_height_m, b_nom, params, wind_ne_mps, heading_rad)
    un, ue = unit(heading_rad)
    tn, te = mission.target_ne_m
    nominal = (mission.final_approach_length_m if loiter_radius is None else
               nominal_final_length_m(mission, params, heading_rad, d_fl, loiter_radius))
    return Approach(
        heading_rad=heading_rad,
        target_ne_m=(tn, te),
        flare_point_ne_m=(tn - d_fl * un, te - d_fl * ue),
        flare_distance_m=d_fl,
        ground_speed_final_mps=ground_speed_along(params.airspeed_at(b_nom), wind_ne_mps,
                                                  heading_rad),
        sink_final_mps=params.sink_at(b_nom),
        nominal_length_m=nominal,
        mission_length_m=mission.final_approach_length_m,
        flare_height_m=mission.flare_height_m,
    )


def _virtual_goal(approach: Approach, length_m: float, t_pre_s: float,
                  wind_ne_mps) -> tuple[float, float, float]:
    en, ee = approach.entry_ne_m(length_m)
    return (en - wind_ne_mps[0] * t_pre_s, ee - wind_ne_mps[1] * t_pre_s, approach.heading_rad)


def entry_paths(pose, approach: Approach, length_m: float, t_pre_s: float,
                wind_ne_mps, params: GuidanceParams):
    """Dubins paths (air mass) from ``pose`` (north_m, east_m, heading_rad) to the entry of
    a final leg of ``length_m``, reached after ``t_pre_s``; shortest first."""
    goal = _virtual_goal(approach, length_m, t_pre_s, wind_ne_mps)
    return dubins_paths(pose, goal, params.turn_radius_m)


def earliest_entry_time_s(pose, approach: Approach, length_m: float, wind_ne_mps,
                          params: GuidanceParams) -> float:
    """Earliest time [s] at which the shortest air-mass path can reach the (moving, in the
    air mass) entry of a final leg of ``length_m``: the smallest t >= 0 with
    g(t) = airspeed * t - D(goal(t)) >= 0.

    D jumps where a short path appears or vanishes, so plain fixed-point iteration can
    oscillate between two branches.  Instead march forward with steps -g / (V + |w|)
    (g rises at most that fast on a continuous branch, so no root is stepped over there),
    at least ``ENTRY_TIME_MIN_STEP_S``, then bisect the last step to the first t with g >= 0.
    """
    v = params.airspeed_mps
    rate = v + math.hypot(*wind_ne_mps)

    def g(t):
        return v * t - entry_paths(pose, approach, length_m, t, wind_ne_mps, params)[0].length_m

    t_prev, t = 0.0, 0.0
    g_t = g(t)
    for _ in range(ENTRY_TIME_MAX_STEPS):
        if g_t >= 0.0:
            break
        t_prev, t = t, t + max(-g_t / rate, ENTRY_TIME_MIN_STEP_S)
        g_t = g(t)
    if g_t < 0.0 or t == 0.0:
        return t
    lo, hi = t_prev, t
    for _ in range(ENTRY_TIME_BISECTIONS):
        mid = 0.5 * (lo + hi)
        if g(mid) >= 0.0:
            hi = mid
        else:
            lo = mid
    return hi


def height_needed_m(pose, approach: Approach, length_m: float, wind_ne_mps,
                    params: GuidanceParams) -> tuple[float, float]:
    """Height [m] needed to fly the shortest path to the entry and the final leg of
    ``length_m``, including the flare height and the arrival margin; and the time [s] of
    the path to the entry (``earliest_entry_time_s``)."""
    t = earliest_entry_time_s(pose, approach, length_m, wind_ne_mps, params)
    h = (approach.flare_height_m + approach.final_height_m(length_m)
         + params.sink_rate_mps * t + params.arrival_height_margin_m)
    return h, t


def pre_final_time_s(height_m: float, approach: Approach, length_m: float,
                     params: GuidanceParams) -> float:
    """Time [s] left before the final leg if it starts at the planned height (margin kept)."""
    spare = (height_m - params.arrival_height_margin_m - approach.flare_height_m
             - approach.final_height_m(length_m))
    return spare / params.sink_rate_mps


def energy_residual_m(pose, height_m: float, approach: Approach, length_m: float,
                      wind_ne_mps, params: GuidanceParams) -> float:
    """Air path [m] the height allows before the final leg minus the shortest path to its
    entry: > 0 too high (path must be lengthened), < 0 too low."""
    t_pre = pre_final_time_s(height_m, approach, length_m, params)
    if t_pre <= 0.0:
        return params.airspeed_mps * t_pre - entry_paths(
            pose, approach, length_m, 0.0, wind_ne_mps, params)[0].length_m
    d = entry_paths(pose, approach, length_m, t_pre, wind_ne_mps, params)[0].length_m
    return params.airspeed_mps * t_pre - d


@dataclass(frozen=True)
class LegSolution:
    """A final-leg length and its energy residual [m of air path] (> 0: to spare).

    ``status``: 'matched' (residual ~0); 'low' (even the shortest leg is short); 'high'
    (even the longest leaves some to spare); 'jump': the residual changes sign by a jump
    of the shortest path (a short path to the entry ceases to exist between
    ``length_m``, high by ``residual_m``, and ``alt_length_m``, low by
    ``-alt_residual_m``, which needs a loop); 'jump_long' is the same choice resolved
    to the long side."""

    length_m: float
    residual_m: float
    status: str
    alt_length_m: float | None = None
    alt_residual_m: float | None = None


def solve_final_length(pose, height_m: float, approach: Approach, wind_ne_mps,
                       params: GuidanceParams) -> LegSolution:
    """The final-leg length in [min, max] (see params) whose approach uses the height
    exactly (residual 0), by bisection between the ends."""
    l_min = params.final_leg_min_fraction * approach.mission_length_m
    l_max = params.final_leg_max_factor * approach.nominal_length_m

    def f(length):
        return energy_residual_m(pose, height_m, approach, length, wind_ne_mps, params)

    f_lo = f(l_min)
    if f_lo <= 0.0:
        return LegSolution(l_min, f_lo, 'low')
    f_hi = f(l_max)
    if f_hi > 0.0:
        return LegSolution(l_max, f_hi, 'high')
    lo, hi = l_min, l_max
    for _ in range(BISECTION_ITERATIONS):
        mid = 0.5 * (lo + hi)
        f_mid = f(mid)
        if f_mid > 0.0:
            lo, f_lo = mid, f_mid
        else:
            hi, f_hi = mid, f_mid
    if f_lo <= MATCH_TOLERANCE_M:
        return LegSolution(lo, f_lo, 'matched')
    # The shortest Dubins length jumps (by up to a loop) where a short path ceases to
    # exist, so f can change sign by a jump: report both sides.
    return LegSolution(lo, f_lo, 'jump', hi, f_hi)


def s_turn_along_speed_mps(params: GuidanceParams, angle_rad: float,
                           w_along_mps: float) -> float:
    """Mean ground speed [m/s] along the line while S-turning at ``angle_rad`` off it at
    ``brake_sym_max``: straight legs across the corridor (2 x half-width) and reversals
    through twice the angle at the planned turn rate (in the air mass)."""
    v = params.airspeed_at(s_turn_brake(params, w_along_mps))
    rate = params.plan_turn_rate_radps
    width = 2.0 * params.s_turn_half_width_turn_radii * params.turn_radius_m
    if angle_rad <= 1e-6:
        return v + w_along_mps
    t_leg = width / (v * math.sin(angle_rad))
    t_rev = 2.0 * angle_rad / rate
    air_along = v * math.cos(angle_rad) * t_leg + 2.0 * v * math.sin(angle_rad) / rate
    return air_along / (t_leg + t_rev) + w_along_mps


def s_turn_glide(params: GuidanceParams, w_along_mps: float,
                 angle_rad: float | None = None) -> float:
    """Ground glide ratio along the line with S-turns (``s_turn_max_angle_rad`` unless
    given) at ``brake_sym_max``; negative if the wind carries the vehicle back."""
    angle = params.s_turn_max_angle_rad if angle_rad is None else angle_rad
    return (s_turn_along_speed_mps(params, angle, w_along_mps)
            / params.sink_at(s_turn_brake(params, w_along_mps)))


def s_turn_angle_rad(params: GuidanceParams, required_glide: float,
                     w_along_mps: float) -> float:
    """The S-turn angle whose mean glide along the line is ``required_glide`` (the largest
    angle if even that is not enough)."""
    lo, hi = 0.0, params.s_turn_max_angle_rad
    if s_turn_glide(params, w_along_mps, hi) >= required_glide:
        return hi
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if s_turn_glide(params, w_along_mps, mid) > required_glide:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def predicted_miss_m(sol: LegSolution, approach: Approach, wind_ne_mps,
                     params: GuidanceParams, long_side: bool = False) -> float:
    """Ground distance [m] the final leg could not correct if the plan ``sol`` (its long
    side if ``long_side``) were flown: an excess beyond what brake and S-turns burn on the
    leg, or a deficit beyond what releasing the brake recovers."""
    length, residual = ((sol.alt_length_m, sol.alt_residual_m) if long_side
                        else (sol.length_m, sol.residual_m))
    un, ue = approach.unit_ne
    w_along = un * wind_ne_mps[0] + ue * wind_ne_mps[1]
    g_nom = max(approach.ground_speed_final_mps, MIN_GROUND_SPEED_MPS) / approach.sink_final_mps
    g_0 = max(ground_speed_along(params.airspeed_mps, wind_ne_mps, approach.heading_rad),
              MIN_GROUND_SPEED_MPS) / params.sink_rate_mps
    g_s = max(s_turn_glide(params, w_along), MIN_GROUND_SPEED_MPS / params.sink_rate_mps)
    height = residual * params.sink_rate_mps / params.airspeed_mps
    if height >= 0.0:
        burn = length * max(0.0, 1.0 / g_s - 1.0 / g_nom)
        return max(0.0, height - burn) * g_s
    recover = length * max(0.0, 1.0 / g_nom - 1.0 / g_0)
    return max(0.0, -height - recover) * g_0


def resolve_jump(sol: LegSolution, approach: Approach, wind_ne_mps,
                 params: GuidanceParams) -> LegSolution:
    """At a jump, take the side with the smaller predicted miss."""
    if sol.status != 'jump':
        return sol
    if (predicted_miss_m(sol, approach, wind_ne_mps, params, long_side=True)
            < predicted_miss_m(sol, approach, wind_ne_mps, params)):
        return LegSolution(sol.alt_length_m, sol.alt_residual_m, 'jump_long',
                           sol.length_m, sol.residual_m)
    return sol


def final_glide_brake(required_glide: float, approach_heading_rad: float, wind_ne_mps,
                      params: GuidanceParams) -> tuple[float, float]:
    """Symmetric brake in [0, brake_sym_max] whose ground glide ratio along the leg is
    closest to ``required_glide`` (ground distance per height); and the steepest ground
    glide ratio the brake can give (for the S-turn decision).

    The brake model is linear in airspeed and sink, so the glide is monotonic in the
    brake, but either way: a canopy whose brake cuts the sink more than the airspeed
    glides flatter braked in still air (and steeper only in a headwind)."""
    def glide(b):
        return ground_speed_along(params.airspeed_at(b), wind_ne_mps,
                                  approach_heading_rad) / params.sink_at(b)

    b_max = params.brake_sym_max
    g0, g_max = glide(0.0), glide(b_max)
    steep_b, flat_b = (b_max, 0.0) if g_max <= g0 else (0.0, b_max)
    g_steep, g_flat = min(g0, g_max), max(g0, g_max)
    if required_glide >= g_flat:
        return flat_b, g_steep
    if required_glide <= g_steep:
        return steep_b, g_steep
    lo, hi = steep_b, flat_b          # glide(lo) < required < glide(hi)
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if glide(mid) > required_glide:
            hi = mid
        else:
            lo = mid
    return 0.5 * (lo + hi), g_steep


def brake_glide_sign(approach_heading_rad: float, wind_ne_mps,
                     params: GuidanceParams) -> float:
    """+1 if braking steepens the ground glide along the leg, -1 if it flattens it."""
    def glide(b):
        return ground_speed_along(params.airspeed_at(b), wind_ne_mps,
                                  approach_heading_rad) / params.sink_at(b)
    return 1.0 if glide(params.brake_sym_max) <= glide(0.0) else -1.0


def s_turn_brake(params: GuidanceParams, w_along_mps: float) -> float:
    """The brake S-turns are flown with: whichever of 0 and ``brake_sym_max`` gives the
    steeper glide along the line."""
    b = params.brake_sym_max
    braked = (params.airspeed_at(b) + w_along_mps) / params.sink_at(b)
    free = (params.airspeed_mps + w_along_mps) / params.sink_rate_mps
    return b if braked <= free else 0.0

