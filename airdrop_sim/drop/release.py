"""From a scenario to the initial state and the wind field of a drop."""

from __future__ import annotations

import math

import numpy as np

from airdrop_sim.analysis.trim import Trim, glide_state, trim_glide
from airdrop_sim.environment import (
    DiscreteGust, DrydenTurbulence, ShearProfile, SteadyWind, WindParams, make_wind_field)
from airdrop_sim.model import state as st
from airdrop_sim.model.simulate import Plant
from airdrop_sim.scenario import Scenario


def release_trim(plant: Plant, scenario: Scenario) -> Trim:
    """The steady glide at the release altitude (MSL), the state the drop starts from."""
    return trim_glide(plant, scenario.drop_zone.ground_altitude_m + scenario.release.height_m)


def release_state(plant: Plant, scenario: Scenario, trim: Trim) -> np.ndarray:
    """Trim glide placed at the release point and heading (air-relative: the canopy is
    released flying, so the wind is added to its ground velocity)."""
    rel = scenario.release
    north = scenario.target_ne_m[0] + rel.offset_from_target_ne_m[0]
    east = scenario.target_ne_m[1] + rel.offset_from_target_ne_m[1]
    gamma = math.atan2(trim.descent_speed_mps, trim.horizontal_speed_mps)
    theta_c = math.radians(trim.theta_deg)
    theta_b = math.radians(trim.payload_theta_deg)
    x = glide_state(trim.airspeed_mps, gamma, theta_c, theta_b, rel.height_m,
                    math.radians(rel.heading_deg))
    x[st.JOINT_POSITION_NED] = [north, east, -rel.height_m]
    return x


def wind_params(scenario: Scenario, airspeed_mps: float, seed: int) -> WindParams:
    w = scenario.wind
    top = max(300.0, w.reference_height_m)
    shear = ShearProfile(enabled=w.shear, reference_height_m=w.reference_height_m,
                         boundary_layer_top_m=top)
    turbulence = DrydenTurbulence(level=w.turbulence, airspeed_mps=airspeed_mps,
                                  duration_s=scenario.max_duration_s + 10.0)
    gusts = tuple(DiscreteGust(g.start_s, g.duration_s, tuple(g.amplitude_ned_mps))
                  for g in w.gusts)
    return WindParams(steady=SteadyWind(w.speed_mps, w.from_deg), shear=shear,
                      turbulence=turbulence, gusts=gusts, seed=seed)


def build_wind(scenario: Scenario, airspeed_mps: float, seed: int):
    return make_wind_field(wind_params(scenario, airspeed_mps, seed),
                           scenario.drop_zone.ground_altitude_m)
