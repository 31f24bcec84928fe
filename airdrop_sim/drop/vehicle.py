"""Vehicle figures the guidance plans with, measured on the 9-DoF model itself."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.model import state as st
from airdrop_sim.model.simulate import Plant, simulate


@dataclass(frozen=True)
class VehicleFigures:
    """Steady-glide and turn performance at one altitude (still air)."""

    altitude_m: float
    airspeed_mps: float
    horizontal_speed_mps: float
    sink_rate_mps: float
    glide_ratio: float
    turn_rate_per_delta_a_radps: float     # small-deflection slope, right brake positive
    max_turn_rate_radps: float             # at the asymmetric brake the plans count on
    full_turn_rate_radps: float            # at the full asymmetric stroke
    braked_airspeed_factor: float          # horizontal speed at full symmetric brake / unbraked
    braked_sink_factor: float
    turn_time_constant_s: float            # track rate reaches 63 % of steady after a step


STEADY_FROM_S = 25.0        # the step response is taken as settled from here
DELTA_A_PLAN = 0.6          # asymmetric stroke the plans count on; the rest is a reserve


def _turn_response(plant: Plant, x0, brake_right: float) -> tuple[float, float]:
    """(steady track rate [rad/s], 63 % rise time [s]) after a right-brake step."""
    traj = simulate(plant, x0, 40.0, controls=(0.0, brake_right), record_every=5,
                    stop_at_touchdown=False)
    v = traj.x[:, st.JOINT_VELOCITY_NED]
    track = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    tail = traj.t_s > STEADY_FROM_S
    steady = float(np.polyfit(traj.t_s[tail], track[tail], 1)[0])
    if not steady > 0.0:
        raise ValueError(f'right brake {brake_right} turns the canopy at {steady:.4f} rad/s: '
                         'a right-brake step must turn it right (steering geometry or '
                         'aerodynamic derivatives of the preset)')
    return steady, rise_time_s(traj.t_s, np.gradient(track, traj.t_s), steady)


def rise_time_s(t_s, rate, steady: float) -> float:
    """When the rate reaches 63 % of ``steady`` for good: the first sample after the last
    one below it, before the settled tail.  The brake step jolts the ground track at once
    (a side force before any yaw), and on a heavy canopy that jolt alone passes 63 %,
    which a first crossing would take for the rise (CIMSA P1: 0 s)."""
    rising = np.asarray(t_s) <= STEADY_FROM_S
    below = np.flatnonzero(rising & (np.asarray(rate) < 0.63 * steady))
    if below.size == 0:
        raise ValueError('the turn rate never falls below 63 % of its steady value: '
                         'no rise time to measure')
    return float(t_s[below[-1] + 1])


def vehicle_figures(plant: Plant, altitude_m: float,
                    delta_a_plan: float = DELTA_A_PLAN) -> VehicleFigures:
    """Figures at ``altitude_m`` [m]: the turn rate plans count on at ``delta_a_plan`` of the
    asymmetric stroke, and the one the full stroke gives."""
    trim = trim_glide(plant, altitude_m)
    braked = trim_glide(plant, altitude_m, 1.0)
    x0 = trim.state.copy()
    x0[st.JOINT_POSITION_NED_AT + 2] = -altitude_m - 1000.0    # room to turn, same density
    small, rise = _turn_response(plant, x0, 0.1)
    turn_plan, _ = _turn_response(plant, x0, delta_a_plan)
    turn_full, _ = _turn_response(plant, x0, 1.0)
    slope = small / 0.1
    # plain floats: the GNC parameters built from these are validated as Python types
    return VehicleFigures(*(float(v) for v in (
        altitude_m, trim.airspeed_mps, trim.horizontal_speed_mps, trim.descent_speed_mps,
        trim.glide_ratio, slope, turn_plan, turn_full,
        braked.horizontal_speed_mps / trim.horizontal_speed_mps,
        braked.descent_speed_mps / trim.descent_speed_mps, rise)))


def turn_radius_m(figures: VehicleFigures) -> float:
    return figures.horizontal_speed_mps / max(figures.max_turn_rate_radps, 1e-6)
