"""The weave on the final line: a detour off the line burns the excess height a brake without
glide authority cannot, closed loop on the measured height.

Vehicle: GPDAS-class defaults, but the brake cuts airspeed and sink alike (-12.5 % / -13.5 %
at full brake, as the 9-DoF gpdas canopy does), so braking hardly changes the glide; S-turns
only farther out than 4 turn radii (2 + 2, as the drop configuration sets them).  Planned
turn radius 15.7 / (0.8 x 0.12) = 163.5 m; still air.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from airdrop_gnc.guidance import GuidanceParams, Mission, guidance_init, guidance_step
from airdrop_gnc.guidance import planner as pl
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate

PARAMS = GuidanceParams(airspeed_change_full_brake=-0.125, sink_change_full_brake=-0.135,
                        s_turn_min_distance_turn_radii=2.0, s_turn_room_turn_radii=2.0,
                        s_turn_trigger_ratio=1.03, adapt_glide=False, weave_final=True)
MISSION = Mission(loiter_radius_m=200.0, final_approach_length_m=300.0, flare_height_m=8.0)
R_M = PARAMS.turn_radius_m


def nav(t, n, e, h, psi, speed=15.7, sink=3.74):
    return NavEstimate(t_s=t, position_ned_m=np.array([n, e, -h], dtype=float),
                       velocity_ned_mps=np.array([speed * math.cos(psi), speed * math.sin(psi),
                                                  sink]),
                       quat_frd_to_ned=np.array([math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2)]),
                       rates_frd_radps=np.zeros(3), heading_rad=psi, covariance=np.eye(9))


def calm(t):
    return WindEstimate(t_s=t, wind_ned_mps=np.zeros(3), airspeed_mps=15.7,
                        covariance=np.eye(3), converged=True)


def on_line_state(**kw):
    """On the final line (heading north, through the target at the origin)."""
    fields = dict(started=True, phase='final_approach', on_final_line=True,
                  final_line_heading_rad=0.0, approach_heading_rad=0.0)
    fields.update(kw)
    return dataclasses.replace(guidance_init(MISSION, PARAMS, 0.0), **fields)


def slope_height_m(along_m):
    """Height on the brakes-off glide slope ``along_m`` before the flare point."""
    return MISSION.flare_height_m + along_m / PARAMS.glide_ratio


def flare_point_north_m():
    return pl.make_approach(MISSION, PARAMS, 0.0, (0.0, 0.0)).flare_point_ne_m[0]


def step(state, along_m, height_m, psi=0.0, cross_m=0.0):
    return guidance_step(state, nav(0.0, flare_point_north_m() - along_m, cross_m, height_m, psi),
                         calm(0.0), MISSION, PARAMS, 0.0)


@pytest.mark.parametrize('psi, side', [(0.2, 1), (-0.2, -1)])
def test_high_on_the_line_close_in_the_weave_turns_out_the_way_it_heads(psi, side):
    """500 m out (3.1 turn radii: no S-turn, room for a weave), 15 m above the slope: the
    outward leg is flown at weave_angle_rad (0.8 rad) off the line, on the side the vehicle
    already heads to, with the brake that steepens the glide most."""
    along = 500.0
    state, cmd, changes = step(on_line_state(), along, slope_height_m(along) + 15.0, psi=psi)
    assert changes == ()
    assert 'weave out' in state.status, state.status
    assert state.weave_sign == side and not state.on_final_line
    assert cmd.heading_demand_rad == pytest.approx(side * PARAMS.weave_angle_rad)
    assert cmd.turn_rate_demand_radps * side > 0.0
    assert cmd.brake_sym == pl.s_turn_brake(PARAMS, 0.0)
    # the excess reported is the one over the planned return (1 m margin): ~15 - 1 m
    assert 12.0 <= state.height_excess_m <= 15.0


def test_on_the_slope_no_weave():
    along = 500.0
    state, _, _ = step(on_line_state(), along, slope_height_m(along) + 1.0)
    assert state.status.startswith('final line, glide'), state.status
    assert state.weave_sign == 0 and state.on_final_line


def test_too_close_for_the_detour_no_weave():
    """Closer than weave_final + weave_room = 2 turn radii (327 m): the line is flown."""
    along = 300.0
    state, _, _ = step(on_line_state(), along, slope_height_m(along) + 15.0)
    assert state.status.startswith('final line, glide'), state.status
    assert state.weave_sign == 0


def test_once_the_detour_has_burnt_the_excess_it_flies_back():
    """On the outward leg, 60 m right of the line heading 0.8 rad off it, with only the
    height the shortest path back onto the last stretch needs: the return (a Dubins path
    to the entry one turn radius before the flare point) begins, turning left."""
    along, cross, psi = 700.0, 60.0, PARAMS.weave_angle_rad
    state = on_line_state(on_final_line=False, weave_sign=1)
    approach = pl.make_approach(MISSION, PARAMS, 0.0, (0.0, 0.0))
    pose = (flare_point_north_m() - along + 15.7 * PARAMS.turn_lag_s * math.cos(psi),
            cross + 15.7 * PARAMS.turn_lag_s * math.sin(psi), psi)
    need, _ = pl.height_needed_m(pose, approach, R_M, (0.0, 0.0),
                                 dataclasses.replace(PARAMS, arrival_height_margin_m=1.0))
    state, cmd, _ = step(state, along, need + 3.74 * PARAMS.turn_lag_s - 0.5, psi=psi,
                         cross_m=cross)
    assert state.weave_sign == 0 and state.weave_return
    assert state.status.startswith('weave back'), state.status
    assert cmd.turn_rate_demand_radps < 0.0
    # back on the line (heading and cross-track within the capture corridor): line tracking
    state, _, _ = step(state, 250.0, slope_height_m(250.0), psi=0.05, cross_m=10.0)
    assert state.on_final_line and not state.weave_return
    assert state.status.startswith('final line'), state.status


def test_in_a_wind_above_its_limit_no_weave():
    """The same high pose as above, in a 3 m/s wind estimate: with weave_max_wind_mps
    2 m/s the line is flown; at 4 m/s allowed the weave turns out (a tailwind: higher
    still above the slope)."""
    along, wind = 500.0, WindEstimate(t_s=0.0, wind_ned_mps=np.array([3.0, 0.0, 0.0]),
                                      airspeed_mps=15.7, covariance=np.eye(3), converged=True)
    for limit, weaves in ((2.0, False), (4.0, True)):
        params = dataclasses.replace(PARAMS, weave_max_wind_mps=limit)
        state, _, _ = guidance_step(
            on_line_state(), nav(0.0, flare_point_north_m() - along, 0.0,
                                 slope_height_m(along) + 15.0, 0.2), wind, MISSION, params, 0.0)
        assert ('weave out' in state.status) == weaves, (limit, state.status)


def test_weave_parameters_are_validated():
    from airdrop_sim.params_io import ParameterError, validate
    with pytest.raises(ParameterError, match='weave_angle_rad'):
        validate(dataclasses.replace(PARAMS, weave_angle_rad=2.0))
    with pytest.raises(ParameterError, match='weave_max_wind_mps'):
        validate(dataclasses.replace(PARAMS, weave_max_wind_mps=0.0))


# --- closed loop: the 3-DoF kinematic plant of kinematic_plant.py ----------------------------

def _calm_misses(weave: bool) -> list[float]:
    """GPDAS-like plant whose brake has no glide authority, released 3 km out at 1500 m
    from 8 bearings (the closed-loop tests' gpdas_calm cases)."""
    import guidance_test_kinematic_plant as kp   # conftest.py loads it
    plant = dataclasses.replace(kp.GPDAS, airspeed_change_full_brake=-0.125,
                                sink_change_full_brake=-0.135)
    params = kp.guidance_params_for(plant, s_turn_min_distance_turn_radii=2.0,
                                    s_turn_room_turn_radii=2.0, s_turn_trigger_ratio=1.03,
                                    entry_clearance_turn_radii=1.0, commit_final_turn=True,
                                    weave_final=weave)
    offsets = (0, 90, 180, -90, 45, -135, 135, -45)
    out = []
    for i, off in enumerate(offsets):
        b = math.radians(45 * i)
        f = kp.fly(plant, params, MISSION, (3000 * math.cos(b), 3000 * math.sin(b)), 1500.0,
                   b + math.pi + math.radians(off))
        assert f.landed
        out.append(f.miss_m(MISSION.target_ne_m))
    return out


def test_closed_loop_the_weave_cuts_the_long_landings_of_a_brake_without_authority():
    """Without the weave, the three cases that reach the line high land 36-39 m long; the
    weave burns part of it (30-32 m), and the others are unchanged (7-11 m)."""
    without, with_weave = _calm_misses(False), _calm_misses(True)
    assert max(without) > 36.0
    assert max(with_weave) <= 33.0
    assert sum(with_weave) < sum(without) - 15.0
    assert all(w <= o + 0.5 for w, o in zip(with_weave, without))
