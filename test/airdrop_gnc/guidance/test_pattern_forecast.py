"""Until the wind estimate first converges, the mission's wind forecast stands in for it
(``forecast_until_converged``, off by default: see the README), not still air.

Vehicle: the GPDAS-like canopy of ``kinematic_plant.py``, 1200 m up in a steady 7 m/s
from the west, the wind estimate (exact) withheld for the first seconds as an estimator
that has not yet seen the heading sweep would withhold it.  Planning in still air, the
racetrack is carried downwind out of reach when the estimate comes late.
"""
from __future__ import annotations

import dataclasses
import math

import pytest

import guidance_test_kinematic_plant as kp   # conftest.py loads it
from airdrop_gnc.guidance import Mission

PARAMS = kp.guidance_params_for(kp.GPDAS, terminal_pattern=True, s_turn_half_width_turn_radii=0.5,
                                s_turn_min_distance_turn_radii=2.0, s_turn_room_turn_radii=2.0,
                                entry_clearance_turn_radii=1.0, s_turn_trigger_ratio=1.03,
                                commit_final_turn=True, pattern_homing_need=True,
                                forecast_until_converged=True)
MISSION = Mission(loiter_radius_m=220.0, final_approach_length_m=340.0, flare_height_m=7.5)
TOLD = dataclasses.replace(MISSION, wind_forecast_height_m=(0.0, 3000.0),
                           wind_forecast_from_deg=(270.0, 270.0),
                           wind_forecast_speed_mps=(7.0, 7.0))


def fly(mission, start_ne_m, converged_after_s, params=PARAMS):
    """1200 m up at ``start_ne_m``, heading east (downwind)."""
    return kp.fly(kp.GPDAS, params, mission, start_ne_m, 1200.0, 0.5 * math.pi,
                  kp.steady_wind((0.0, 7.0)), wind_converged_after_s=converged_after_s)


@pytest.mark.parametrize('start_ne_m', [(-1200.0, -1200.0), (1200.0, -600.0)])
def test_a_late_estimate_does_not_cost_the_landing_when_the_wind_was_forecast(start_ne_m):
    """The estimate withheld for 200 s: 724 and 133 m off in still air, 7 and 1 m with
    the forecast (measured)."""
    blind = fly(MISSION, start_ne_m, 200.0)
    told = fly(TOLD, start_ne_m, 200.0)
    assert blind.landed and told.landed
    assert blind.miss_m(MISSION.target_ne_m) > 100.0
    assert told.miss_m(MISSION.target_ne_m) < 15.0


def test_the_status_says_what_it_plans_on():
    told = fly(TOLD, (-1200.0, -1200.0), 40.0)
    early = [s for s in told.statuses[:150] if 'wind not converged' in s]
    assert early and all('planning on the forecast' in s for s in early), early[:2]
    blind = fly(MISSION, (-1200.0, -1200.0), 40.0)
    assert any('planning in still air' in s for s in blind.statuses[:150])


def test_once_converged_the_estimate_rules():
    """Converged from the start, the forecast (here 3 m/s from the north, wrong) is not
    used outside the drift-down: the flight is the one told nothing."""
    wrong = dataclasses.replace(MISSION, wind_forecast_height_m=(0.0,),
                                wind_forecast_from_deg=(0.0,), wind_forecast_speed_mps=(3.0,))
    assert fly(wrong, (-1200.0, -1200.0), 0.0).touchdown_ne_m == \
        fly(MISSION, (-1200.0, -1200.0), 0.0).touchdown_ne_m


def test_off_by_default_it_plans_in_still_air():
    off = dataclasses.replace(PARAMS, forecast_until_converged=False)
    assert not kp.guidance_params_for(kp.GPDAS).forecast_until_converged
    assert fly(TOLD, (1200.0, -600.0), 200.0, params=off).touchdown_ne_m == \
        fly(MISSION, (1200.0, -600.0), 200.0).touchdown_ne_m
