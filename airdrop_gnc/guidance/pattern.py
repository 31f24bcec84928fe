"""The terminal racetrack: a downwind leg beside the final line, and the 180 deg turn
from it onto the final line where the height left meets what that turn and the final
leg from its end need.

Positions are in the final leg's frame of an ``Approach``: ``along`` = metres still to
fly to the flare point along the final heading ``u`` (negative: past it), ``cross`` =
metres right of the final line.  ``side`` = +1 puts the downwind leg right of the
final line and turns clockwise (heading rate > 0); -1 mirrors it.  The leg lies two
planned turn radii from the line, so the turn onto the line is a half circle.  Pure
functions of plain numbers; headings radians clockwise from north, wind the velocity
of the air (north, east) [m/s].
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from airdrop_gnc.guidance import planner as pl
from airdrop_gnc.guidance.params import GuidanceParams

LEG_OFFSET_TURN_RADII = 2.0      # downwind leg to final line: a half circle apart
ENTRY_UPWIND_TURN_RADII = 1.0    # the leg starts this far upwind of the flare point
ON_LEG_CROSS_TURN_RADII = 0.5    # on the leg: within this of it ...
ON_LEG_HEADING_RAD = math.pi / 4.0   # ... and heading downwind within this
RELATCH_HEADING_RAD = math.radians(20.0)   # the wind turned: the racetrack turns with it
TURN_BACK_HEADING_RAD = 2.0 * math.pi / 3.0   # turned away further: turn the pattern's way


def leg_offset_m(params: GuidanceParams) -> float:
    """Distance [m] of the downwind leg from the final line."""
    return LEG_OFFSET_TURN_RADII * params.turn_radius_m


def entry_ne_m(approach: pl.Approach, params: GuidanceParams, side: int) -> tuple[float, float]:
    """Upwind end of the downwind leg (north, east) [m]: where homing aims."""
    un, ue = approach.unit_ne
    fn, fe = approach.flare_point_ne_m
    up = ENTRY_UPWIND_TURN_RADII * params.turn_radius_m
    off = side * leg_offset_m(params)
    # right of heading u is (-ue, un)
    return fn + up * un - off * ue, fe + up * ue + off * un


def offset_from_leg_m(approach: pl.Approach, params: GuidanceParams, side: int,
                      pos_ne_m) -> float:
    """Cross-track [m] from the downwind leg, in the final line's right-positive sense."""
    return approach.cross_track_m(pos_ne_m) - side * leg_offset_m(params)


def downwind_course_rad(approach: pl.Approach, params: GuidanceParams, side: int,
                        pos_ne_m) -> float:
    """Ground course [rad] that holds the downwind leg (lookahead law)."""
    offset = offset_from_leg_m(approach, params, side, pos_ne_m)
    lookahead = params.line_lookahead_turn_radii * params.turn_radius_m
    # flying downwind the final line's right is on the left: a positive offset is
    # corrected by turning toward the line, clockwise of the downwind course
    return approach.heading_rad + math.pi + math.atan(offset / lookahead)


def on_leg(approach: pl.Approach, params: GuidanceParams, side: int, pos_ne_m,
           heading_rad: float) -> bool:
    """Close to the downwind leg and heading down it."""
    offset = offset_from_leg_m(approach, params, side, pos_ne_m)
    heading_err = pl.wrap_pi(heading_rad - (approach.heading_rad + math.pi))
    return (abs(offset) <= ON_LEG_CROSS_TURN_RADII * params.turn_radius_m
            and abs(heading_err) <= ON_LEG_HEADING_RAD)


def final_height_m(approach: pl.Approach, params: GuidanceParams, length_m: float,
                   wind_ne_mps) -> float:
    """Height [m] a final leg of ``length_m`` burns, planned into a headwind
    ``pattern_headwind_margin`` stronger than ``wind_ne_mps`` and at a sink rate
    ``pattern_sink_margin`` higher."""
    slower = params.pattern_headwind_margin * math.hypot(*wind_ne_mps)
    speed = max(approach.ground_speed_final_mps - slower, pl.MIN_GROUND_SPEED_MPS)
    return approach.sink_final_mps * (1.0 + params.pattern_sink_margin) * length_m / speed


@dataclass(frozen=True)
class TurnFinal:
    """The turn onto the final line if begun now."""

    height_needed_m: float     # turn + final leg from its end + flare height + margin
    along_end_m: float         # the final leg's length from the turn's end [m]
    turn_time_s: float


def turn_final_need(approach: pl.Approach, params: GuidanceParams, side: int,
                    pose, wind_ne_mps) -> TurnFinal:
    """Height [m] a turn of sign ``side`` begun at ``pose`` (north, east, heading) onto
    the final heading needs: its arc at the planned rate in the air mass, carried by the
    wind for its duration, then the final leg from where it ends (at the final brake)."""
    pn, pe, psi = pose
    r = params.turn_radius_m
    sweep = (side * (approach.heading_rad - psi)) % (2.0 * math.pi)
    t_turn = sweep / params.plan_turn_rate_radps
    psi_end = psi + side * sweep
    # centre of the turn is r to the turning side of the heading
    air_n = side * r * (math.sin(psi_end) - math.sin(psi))
    air_e = -side * r * (math.cos(psi_end) - math.cos(psi))
    un, ue = approach.unit_ne
    moved_along = ((air_n + wind_ne_mps[0] * t_turn) * un
                   + (air_e + wind_ne_mps[1] * t_turn) * ue)
    along_end = approach.along_to_flare_m((pn, pe)) - moved_along
    h_final = final_height_m(approach, params, max(along_end, 0.0), wind_ne_mps)
    h_need = (approach.flare_height_m + h_final
              + params.sink_rate_mps * (1.0 + params.pattern_sink_margin) * t_turn
              + params.arrival_height_margin_m)
    return TurnFinal(height_needed_m=h_need, along_end_m=along_end, turn_time_s=t_turn)


def circuit_height_m(approach: pl.Approach, params: GuidanceParams, along_end_m: float,
                     wind_ne_mps) -> float:
    """Height [m] one more racetrack circuit burns when the downwind leg is turned from
    where the final leg would be ``along_end_m`` long: the leg back over the target to
    the upwind end, the two half circles, the downwind leg out again."""
    r = params.turn_radius_m
    length = max(along_end_m, 0.0) + ENTRY_UPWIND_TURN_RADII * r
    v = params.airspeed_mps
    up = max(pl.ground_speed_along(v, wind_ne_mps, approach.heading_rad),
             pl.MIN_GROUND_SPEED_MPS)
    down = max(pl.ground_speed_along(v, wind_ne_mps, approach.heading_rad + math.pi),
               pl.MIN_GROUND_SPEED_MPS)
    t = length / up + length / down + 2.0 * math.pi / params.plan_turn_rate_radps
    return params.sink_rate_mps * t


def join_need_m(approach: pl.Approach, params: GuidanceParams, side: int, pose,
                final_min_m: float, wind_ne_mps) -> float:
    """Height [m] needed from ``pose`` off the downwind leg to turn onto it, fly to it,
    and turn final from it onto a final leg of ``final_min_m``: below this the racetrack
    is out of reach."""
    pn, pe, psi = pose
    course = downwind_course_rad(approach, params, side, (pn, pe))
    t_join = (abs(pl.wrap_pi(course - psi)) / params.plan_turn_rate_radps
              + abs(offset_from_leg_m(approach, params, side, (pn, pe))) / params.airspeed_mps)
    t_turn = math.pi / params.plan_turn_rate_radps
    h_final = final_height_m(approach, params, final_min_m, wind_ne_mps)
    return (approach.flare_height_m + h_final + params.sink_rate_mps * (t_join + t_turn)
            + params.arrival_height_margin_m)


def orbit_time_s(params: GuidanceParams) -> float:
    """Duration [s] of a 360 at the planned turn rate."""
    return 2.0 * math.pi / params.plan_turn_rate_radps


def orbit_fits(approach: pl.Approach, params: GuidanceParams, need: TurnFinal,
               height_m: float, wind_ne_mps) -> bool:
    """Would a 360 on the downwind leg now still leave the height the turn final needs
    after it?  The 360 burns its duration of sink and drifts the leg's position
    downwind by the wind (the final leg from the turn grows by that drift, not by the
    distance the leg would have flown)."""
    t = orbit_time_s(params)
    un, ue = approach.unit_ne
    w_downwind = -(un * wind_ne_mps[0] + ue * wind_ne_mps[1])
    end = max(need.along_end_m, 0.0)
    grown = (final_height_m(approach, params, max(end + w_downwind * t, 0.0), wind_ne_mps)
             - final_height_m(approach, params, end, wind_ne_mps))
    return height_m - params.sink_rate_mps * t >= need.height_needed_m + grown
