"""The summary of a drop, shared by ``airdrop-sim``, the graph and the trace analysis."""

from __future__ import annotations

import math

import numpy as np

__all__ = ['drop_summary', 'heading_difference_deg', 'FINAL_TRACK_S']

FINAL_TRACK_S = 3.0     # the final ground track is the mean velocity over this long


def heading_difference_deg(a_rad: float, b_rad: float) -> float:
    """|a - b| wrapped to [0, 180] degrees."""
    d = (a_rad - b_rad + math.pi) % (2 * math.pi) - math.pi
    return abs(math.degrees(d))


def drop_summary(*, target_ne_m, wind_speed_mps: float, wind_from_deg: float,
                 position_ned_m, velocity_ned_mps, track_t_s, track_velocity_ned_mps,
                 phases, touchdown_s: float, wall_s: float) -> dict:
    """The ``airdrop-sim --json`` keys.

    Args:
        target_ne_m: the scenario's target (north, east) [m].
        wind_speed_mps, wind_from_deg: the scenario's wind (speed 0: no heading to wind).
        position_ned_m, velocity_ned_mps: payload truth at touchdown.
        track_t_s, track_velocity_ned_mps: truth velocity samples (every 0.1 s) [s, m/s].
        phases: (start_s, name) of each guidance phase, in order.
        touchdown_s: flight time [s]; wall_s: wall time of the run [s].
    """
    pos = np.asarray(position_ned_m, dtype=float)
    vel = np.asarray(velocity_ned_mps, dtype=float)
    t = np.asarray(track_t_s, dtype=float)
    v = np.asarray(track_velocity_ned_mps, dtype=float).reshape(-1, 3)
    tail = t > t[-1] - FINAL_TRACK_S
    track = math.atan2(v[tail, 1].mean(), v[tail, 0].mean())
    into_wind = None
    if wind_speed_mps > 0.0:
        into_wind = heading_difference_deg(track, math.radians(wind_from_deg))
    target = np.asarray(target_ne_m, dtype=float)
    return {
        'miss_m': float(np.hypot(*(pos[:2] - target))),
        'landing_enu_m': [float(pos[1]), float(pos[0])],
        'final_heading_to_wind_deg': into_wind,
        'touchdown_vertical_mps': float(vel[2]),
        'touchdown_horizontal_mps': float(np.hypot(vel[0], vel[1])),
        'flight_time_s': float(touchdown_s),
        'phases': [{'name': name, 'start_s': float(ts)} for ts, name in phases],
        'wall_s': float(wall_s),
    }
