"""The racetrack in a strong wind: the height homing counts on (``pattern_homing_need``:
the racetrack's, not the loiter's), and the pass over the target when the vehicle already
heads up the final line downwind of it (``pattern_upwind_pass``).

Vehicle: the GPDAS-like canopy of ``kinematic_plant.py`` (15.7 m/s, 3.74 m/s sink), with the
figures the drop configuration gives a cargo canopy; 7 m/s wind toward the east (the final
heads west).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import guidance_test_kinematic_plant as kp   # conftest.py loads it
from airdrop_gnc.guidance import Mission, guidance_init, guidance_step
from airdrop_gnc.guidance import guidance as gd
from airdrop_gnc.guidance import planner as pl
from airdrop_gnc.navigation.estimate import WindEstimate
from airdrop_sim.params_io import ParameterError, validate

MISSION = Mission(loiter_radius_m=220.0, final_approach_length_m=340.0, flare_height_m=7.5)
WIND_NE = (0.0, 7.0)
WEST = -0.5 * math.pi


def drop_params(**kw):
    kw.setdefault('pattern_homing_need', True)
    return kp.guidance_params_for(kp.GPDAS, terminal_pattern=True,
                                  s_turn_half_width_turn_radii=0.5,
                                  s_turn_min_distance_turn_radii=2.0, s_turn_room_turn_radii=2.0,
                                  entry_clearance_turn_radii=1.0, s_turn_trigger_ratio=1.03,
                                  commit_final_turn=True, **kw)


def fly(params, converged_after_s, gusty=True, height=1200.0):
    """1200 m south of the target, heading east (downwind), in vertical gusts or not."""
    return kp.fly(kp.GPDAS, params, MISSION, (-1200.0, 0.0), height, 0.5 * math.pi,
                  kp.steady_wind(WIND_NE), wind_converged_after_s=converged_after_s,
                  gust_down=kp.vertical_gust(3) if gusty else None)


def turning_steps(flight):
    return [k for k, s in enumerate(flight.statuses) if 'turning to find the wind' in s]


# --- wind_id_turn --------------------------------------------------------------------------

def test_in_gusty_air_homing_turns_until_the_wind_converges():
    """Gusts measured (sigma above 0.7 m/s) within the first seconds, the estimate
    converged at 60 s: one stretch of turning at the planned rate, the loiter's way,
    ending at 60 s; then homing, and a landing near the target."""
    params = drop_params(wind_id_turn=True, final_crab=True)
    f = fly(params, 60.0)
    steps = turning_steps(f)
    assert steps and steps[0] * 0.25 <= 10.0, steps[:3]
    assert steps == list(range(steps[0], steps[-1] + 1))
    assert abs((steps[-1] + 1) * 0.25 - 60.0) <= 0.5
    for k in steps[1:]:
        assert f.commands[k].turn_rate_demand_radps == pytest.approx(params.plan_turn_rate_radps)
    assert f.landed and f.miss_m(MISSION.target_ne_m) <= 30.0   # (measured: 6 m)


def test_in_smooth_air_there_is_no_turn_and_the_flight_is_unchanged():
    on = fly(drop_params(wind_id_turn=True), 60.0, gusty=False)
    off = fly(drop_params(), 60.0, gusty=False)
    assert not turning_steps(on)
    assert on.touchdown_ne_m == off.touchdown_ne_m


def test_in_smooth_air_a_ground_speed_that_shows_a_wind_starts_the_turn():
    """Smooth air, homing downwind in 7 m/s: 22.7 m/s over the ground on 15.7 m/s of
    airspeed, beyond the 2-m/s gate, so it turns as in gusty air until the estimate
    converges; in calm air the ground speed shows no wind and it does not turn.  (The
    turn costs this canopy its landing here, 88 m long against 1 m without it: the mock
    estimate converges at 60 s whether it turns or not, and no drop configuration but an
    explicit ``--set`` turns the gate on.)"""
    params = drop_params(wind_id_turn=True, wind_id_ground_speed_mps=2.0)
    f = fly(params, 60.0, gusty=False)
    steps = turning_steps(f)
    assert steps and steps[0] * 0.25 <= 10.0, steps[:3]
    assert abs((steps[-1] + 1) * 0.25 - 60.0) <= 0.5
    assert f.landed
    calm = kp.fly(kp.GPDAS, params, MISSION, (-1200.0, 0.0), 1200.0, 0.5 * math.pi,
                  kp.steady_wind((0.0, 0.0)), wind_converged_after_s=60.0)
    assert not turning_steps(calm)


def test_a_negative_ground_speed_gate_is_refused_by_name():
    with pytest.raises(ParameterError, match='wind_id_ground_speed_mps'):
        validate(dataclasses.replace(drop_params(), wind_id_ground_speed_mps=-1.0))


def test_a_wind_that_never_converges_ends_the_turn_after_one_full_circle():
    f = fly(drop_params(wind_id_turn=True, final_crab=True), 1e9)
    steps = turning_steps(f)
    swept = f.states[steps[-1]].wind_id_turned_rad
    assert gd.WIND_ID_MAX_RAD - 0.1 <= swept <= gd.WIND_ID_MAX_RAD + 0.1
    assert f.states[steps[-1] + 1].wind_id is False
    assert f.landed


def test_without_the_height_to_spare_there_is_no_turn():
    """At 700 m homing has some 210 m to spare, less than the turn's 245 m of sink."""
    params = drop_params(wind_id_turn=True, final_crab=True)
    low = fly(params, 60.0, height=700.0)
    assert not turning_steps(low)
    decided = [s.wind_id for s in low.states if s.wind_id is not None]
    assert decided and not any(decided)
    assert low.landed


# --- the height homing counts on -------------------------------------------------------------

def _homing_step(params, pos_ne, height, wind_ne=(0.0, 9.0), sink_var=1.4 ** 2):
    nav = kp._nav(0.0, [pos_ne[0], pos_ne[1], -height, 0.5 * math.pi, 0.0, 0.0],
                  [15.7 + wind_ne[0], wind_ne[1], 3.74])
    wind = WindEstimate(t_s=0.0, wind_ned_mps=np.array([wind_ne[0], wind_ne[1], 0.0]),
                        airspeed_mps=15.7, covariance=np.eye(3) * 0.1, converged=True)
    state = dataclasses.replace(guidance_init(MISSION, params, 0.0), started=True,
                                sink_var_m2ps2=sink_var)
    return guidance_step(state, nav, wind, MISSION, params, 0.0)


def test_with_pattern_homing_need_homing_counts_on_the_racetracks_need():
    """In gusty air, 9 m/s wind, 700 m upwind (west) of the target at 550 m: the loiter's nominal
    approach (a Dubins path to an entry the widened loiter circle pushes out, then its
    final leg into 9 m/s) needs more than the 550 m, so the loiter would leave homing
    for the final approach at once; the racetrack's entry and its shortest turn final
    are within reach, so homing flies on."""
    params = drop_params()
    loiter = dataclasses.replace(params, terminal_pattern=False)
    pos, h = (0.0, -700.0), 550.0
    s_loiter, _, ch_loiter = _homing_step(loiter, pos, h)
    assert [c.phase for c in ch_loiter][-1] == 'final_approach'
    assert 'no energy to burn' in ch_loiter[-1].reason
    s_track, _, ch_track = _homing_step(params, pos, h)
    assert s_track.phase == 'homing', [c.reason for c in ch_track]
    assert 0.0 < s_track.height_needed_m < h
    off = dataclasses.replace(params, pattern_homing_need=False)
    assert [c.phase for c in _homing_step(off, pos, h)[2]][-1] == 'final_approach'
    # in smooth air the option leaves homing as it was
    assert [c.phase for c in _homing_step(params, pos, h, sink_var=0.1 ** 2)[2]][-1] \
        == 'final_approach'


# --- pattern_upwind_pass -------------------------------------------------------------------

GUSTY_VAR = 1.4 ** 2     # the vertical-speed variance moderate turbulence gives
SMOOTH_VAR = 0.1 ** 2


def _racetrack_state(params, sink_var):
    return dataclasses.replace(guidance_init(MISSION, params, 0.0), started=True,
                               phase='energy_management', approach_heading_rad=WEST,
                               pattern_heading_rad=WEST, pattern_side=1,
                               last_wind_ne_mps=WIND_NE, wind_mean_ne_mps=WIND_NE,
                               sink_var_m2ps2=sink_var)


def _step_upwind(params, along_m, height=700.0, sink_var=GUSTY_VAR, north_m=0.0):
    """``along_m`` downwind of the flare point (``north_m`` north of the final line),
    heading up the line (west)."""
    approach = pl.make_approach(MISSION, params, WEST, WIND_NE)
    fn, fe = approach.flare_point_ne_m
    psi = WEST
    nav = kp._nav(0.0, [fn + north_m, fe + along_m, -height, psi, 0.0, 0.0],
                  [15.7 * math.cos(psi) + WIND_NE[0], 15.7 * math.sin(psi) + WIND_NE[1], 3.74])
    wind = WindEstimate(t_s=0.0, wind_ned_mps=np.array([WIND_NE[0], WIND_NE[1], 0.0]),
                        airspeed_mps=15.7, covariance=np.eye(3) * 0.1, converged=True)
    return guidance_step(_racetrack_state(params, sink_var), nav, wind, MISSION, params, 0.0)


def test_heading_up_the_line_downwind_of_the_target_it_passes_over_it():
    """400 m downwind of the flare point at 700 m heading west, in gusty air: with the
    option the racetrack flies the pass up the line (heading held); without it, or in
    smooth air, it turns back east toward the downwind leg first."""
    params = drop_params(pattern_upwind_pass=True)
    state, cmd, _ = _step_upwind(params, 400.0)
    assert state.pattern_pass
    assert 'pass over the target' in state.status
    assert abs(pl.wrap_pi(cmd.heading_demand_rad - WEST)) < math.radians(30.0)
    for other, sink_var in ((drop_params(), GUSTY_VAR), (params, SMOOTH_VAR)):
        state, cmd, _ = _step_upwind(other, 400.0, sink_var=sink_var)
        assert not state.pattern_pass
        assert abs(pl.wrap_pi(cmd.heading_demand_rad - WEST)) > math.radians(90.0)


def test_upwind_of_the_flare_point_it_turns_back_to_the_leg_as_before():
    """Past the flare point (the target behind) the pass would fly away from it."""
    params = drop_params(pattern_upwind_pass=True)
    state, _, _ = _step_upwind(params, -100.0)
    assert not state.pattern_pass


def test_low_on_the_pass_it_becomes_the_final():
    """300 m out at 120 m (a glide of 2.7 needed, within the brake's reach into 7 m/s):
    the pass is the final approach."""
    params = drop_params(pattern_upwind_pass=True)
    state, _, changes = _step_upwind(params, 300.0, height=MISSION.flare_height_m + 110.0)
    assert [c.phase for c in changes] == ['final_approach'], [c.reason for c in changes]
    assert state.on_final_line


def test_off_the_line_with_nothing_to_burn_the_pass_hands_over_to_the_intercept():
    """900 m out and 600 m north of the line at 200 m, heading up it: far outside the
    capture corridor, a glide of 4.7 needed where the brake could steepen it to 1.6 (no
    height to burn).  As the pass it would fly on braked toward a line out of reach;
    with ``pass_low_intercept`` it is the final approach, and with ``low_direct`` too
    its intercept, with no entry within reach, heads straight at the flare point."""
    base = drop_params(pattern_upwind_pass=True)
    state, cmd, changes = _step_upwind(base, 900.0, height=200.0, north_m=600.0)
    assert state.pattern_pass and not changes and cmd.brake_sym > 0.0, state.status
    handed = dataclasses.replace(base, pass_low_intercept=True)
    state, _, changes = _step_upwind(handed, 900.0, height=200.0, north_m=600.0)
    assert [c.phase for c in changes] == ['final_approach'], state.status
    assert 'nothing to burn: intercept the line' in changes[0].reason
    assert not state.pattern_pass and 'intercept' in state.status
    direct = dataclasses.replace(handed, low_direct=True)
    state, cmd, _ = _step_upwind(direct, 900.0, height=200.0, north_m=600.0)
    assert 'straight at the flare point' in state.status, state.status
    fn, fe = pl.make_approach(MISSION, direct, WEST, WIND_NE).flare_point_ne_m
    course = math.atan2(fe - (fe + 900.0), fn - (fn + 600.0))
    assert cmd.heading_demand_rad == pytest.approx(
        pl.heading_for_course(course, direct.airspeed_mps, WIND_NE))
    assert cmd.brake_sym == 0.0
