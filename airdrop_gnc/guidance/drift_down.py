"""Drift-down approach, for a wind near the airspeed: hold station upwind, then drift down.

A canopy whose airspeed hardly exceeds the wind cannot fly a pattern and a final leg
into it: its ground glide upwind is a fraction of the still-air one, and every turn
downwind carries it hundreds of metres away.  It can, though, nearly hover: into the
wind its ground speed is airspeed - wind.  So this approach does not plan the descent
at all (whose length vertical gusts change by a third); it keeps the vehicle where the
last ``final_s`` into the wind would carry it onto the target, whatever the height, and
lands from there:

* **hold** (more than ``final_s`` to go): the ground velocity wanted is
  ``(station - position) / converge_s``.  Out of reach (the air velocity it needs,
  ``a = wanted - wind``, longer than the airspeed: pinned by a wind above the airspeed,
  or far from the station), the heading is along a, the nearest ground velocity there
  is.  Within reach, the surplus airspeed has to go somewhere: along the wind the
  wanted ground speed is flown by the heading's offset from into the wind,
  ``acos((wind - wanted speed downwind) / airspeed)`` (on station, a crab of
  ``acos(wind / airspeed)``), and across it the surplus weaves: the side of the offset
  swaps each time the vehicle is ``half_width_m`` beyond the station on it.  Under
  90 deg of offset a reversal turns through into the wind, so the hold does not loop
  (each loop would drift a turn's time of wind downwind).  Near the station the offset
  may be capped at 90 deg: never faster downwind than the wind, so a lull does not send
  the vehicle past a station it cannot come back to when the wind returns.
* **final** (the last ``final_s``): the heading within ``cone_rad`` of into the wind
  (or wider, ``landing_cone_rad``, as far as keeps the ground speed at most a multiple
  of the airspeed) whose straight-line prediction, position + (airspeed heading +
  wind) t_go, lands nearest the target.

Headings are radians clockwise from north; positions, winds and velocities north-east.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from airdrop_gnc.guidance.planner import wrap_pi

__all__ = ['HoldDemand', 'final_heading_rad', 'hold_demand', 'landing_cone_rad',
           'station_ne_m']

FINAL_HEADING_SAMPLES = 41     # headings tried across the final cone


@dataclass(frozen=True)
class HoldDemand:
    """One step of the station hold.

    Attributes:
        heading_rad: heading demand [rad].
        side: weave side for the next step (+1: right of a, -1: left).
        offset_rad: beta, the heading's offset from the air velocity needed [rad].
        station_error_m: distance from the station [m].
    """

    heading_rad: float
    side: int
    offset_rad: float
    station_error_m: float


def _unit(b: float) -> tuple[float, float]:
    return math.cos(b), math.sin(b)


def station_ne_m(target_ne_m, wind_ne_mps, airspeed_mps: float, upwind_heading_rad: float,
                 final_s: float) -> tuple[float, float]:
    """Where the last ``final_s`` [s], flown into the wind, start: the target less their
    ground displacement (airspeed upwind + wind) * final_s [m]."""
    un, ue = _unit(upwind_heading_rad)
    return (target_ne_m[0] - (airspeed_mps * un + wind_ne_mps[0]) * final_s,
            target_ne_m[1] - (airspeed_mps * ue + wind_ne_mps[1]) * final_s)


def hold_demand(pos_ne_m, station_ne, wind_ne_mps, airspeed_mps: float,
                upwind_heading_rad: float, side: int, converge_s: float,
                half_width_m: float, max_offset_rad: float = math.pi,
                cap_within_m: float = math.inf) -> HoldDemand:
    """The heading that holds the station (see the module): along the wind it flies the
    ground speed (station - position) / ``converge_s`` by its offset from into the wind
    (``upwind_heading_rad``); across it, it weaves on ``side``, reversing
    ``half_width_m`` beyond the station.  The heading stays within ``max_offset_rad``
    of into the wind (pi/2: never faster downwind than the wind carries it, so a lull
    does not send it past a station it cannot come back to) while the station is less
    than ``cap_within_m`` downwind of it (from farther, the turn back is in time)."""
    un, ue = _unit(upwind_heading_rad)
    rn, re = -ue, un                                   # across the wind, to the right
    en, ee = station_ne[0] - pos_ne_m[0], station_ne[1] - pos_ne_m[1]
    side = 1 if side >= 0 else -1
    if -(en * un + ee * ue) >= cap_within_m:
        max_offset_rad = math.pi
    an = en / converge_s - wind_ne_mps[0]
    ae = ee / converge_s - wind_ne_mps[1]
    if math.hypot(an, ae) >= airspeed_mps:
        # the ground velocity wanted is out of reach: the nearest one there is
        off = wrap_pi(math.atan2(ae, an) - upwind_heading_rad)
        off = math.copysign(min(abs(off), max_offset_rad), off)
        return HoldDemand(heading_rad=wrap_pi(upwind_heading_rad + off), side=side,
                          offset_rad=abs(off), station_error_m=math.hypot(en, ee))
    wind_down = -(wind_ne_mps[0] * un + wind_ne_mps[1] * ue)
    want_down = -(en * un + ee * ue) / converge_s
    # ground speed downwind = wind_down - airspeed cos(offset)
    c = (wind_down - want_down) / airspeed_mps
    offset = min(0.0 if c >= 1.0 else math.pi if c <= -1.0 else math.acos(c), max_offset_rad)
    if side * -(en * rn + ee * re) >= half_width_m:      # beyond the station on this side
        side = -side
    return HoldDemand(heading_rad=wrap_pi(upwind_heading_rad + side * offset), side=side,
                      offset_rad=offset, station_error_m=math.hypot(en, ee))


def landing_cone_rad(wind_mps: float, airspeed_mps: float, ground_speed_ratio: float,
                     min_cone_rad: float) -> float:
    """Half-angle [rad] off into the wind of the headings whose ground speed is at most
    ``ground_speed_ratio`` times the airspeed (wind ``wind_mps`` [m/s]), at least
    ``min_cone_rad``: with less wind the final may turn further off it without landing
    faster than in still air (ratio 1).  Ratio 0: ``min_cone_rad``."""
    if ground_speed_ratio <= 0.0:
        return min_cone_rad
    if wind_mps <= 0.0:                 # every heading lands at the airspeed
        return math.pi if ground_speed_ratio >= 1.0 else min_cone_rad
    va = airspeed_mps
    # |va u - w|^2 <= (f va)^2  <=>  cos(off) >= (w^2 + (1 - f^2) va^2) / (2 va w)
    c = (wind_mps ** 2 + (1.0 - ground_speed_ratio ** 2) * va ** 2) / (2.0 * va * wind_mps)
    return max(min_cone_rad, math.acos(max(-1.0, min(1.0, c))))


def final_heading_rad(pos_ne_m, target_ne_m, wind_ne_mps, airspeed_mps: float, t_go_s: float,
                      upwind_heading_rad: float, cone_rad: float) -> tuple[float, float]:
    """The heading within ``cone_rad`` of into the wind whose straight-line landing
    prediction ``t_go_s`` ahead is nearest the target.  Returns (heading [rad],
    predicted miss [m])."""
    best = (upwind_heading_rad, math.inf)
    half = FINAL_HEADING_SAMPLES // 2
    for k in range(2 * half + 1):       # 0, +1, -1, +2, ...: a tie goes to into the wind
        j = (k + 1) // 2 * (1 if k % 2 else -1)
        psi = upwind_heading_rad + cone_rad * j / half
        un, ue = _unit(psi)
        miss = math.hypot(pos_ne_m[0] + (airspeed_mps * un + wind_ne_mps[0]) * t_go_s
                          - target_ne_m[0],
                          pos_ne_m[1] + (airspeed_mps * ue + wind_ne_mps[1]) * t_go_s
                          - target_ne_m[1])
        if miss < best[1] - 1e-9:
            best = (psi, miss)
    return wrap_pi(best[0]), best[1]
