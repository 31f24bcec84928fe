"""The final line in gusty air (``final_crab``): crabbing at the heading offset whose mean
glide along the line is the glide needed, re-solved every step on a fast wind.

Vehicle: GPDAS-class defaults (15.7 m/s, 3.74 m/s sink, planned turn rate 0.096 rad/s,
radius 163.5 m).  Final line heading north through the target at the origin, into a
7 m/s wind from the north (a headwind of 7 m/s: brakes off the ground glide along the
line is (15.7 - 7) / 3.74 = 2.3).  "Gusty" is a vertical-speed sigma of 1.4 m/s, what
the 9-DoF drops measure in moderate turbulence; smooth air 0.1 m/s.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import importlib.util
import statistics
import sys
from pathlib import Path

from airdrop_gnc.guidance import GuidanceParams, Mission, guidance_init, guidance_step
from airdrop_gnc.guidance import guidance as gd
from airdrop_gnc.guidance import planner as pl
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate
from airdrop_sim.params_io import ParameterError, validate

PARAMS = GuidanceParams(adapt_glide=False, final_crab=True)
MISSION = Mission(loiter_radius_m=200.0, final_approach_length_m=300.0, flare_height_m=8.0)
R_M = PARAMS.turn_radius_m
HEADWIND_NE = (-7.0, 0.0)
GUSTY_VAR = 1.4 ** 2
SMOOTH_VAR = 0.1 ** 2


def nav(t, n, e, h, psi, wind_ne=HEADWIND_NE, speed=15.7, sink=3.74):
    """Flying heading ``psi`` at ``speed`` through the air, carried by ``wind_ne``."""
    vel = [speed * math.cos(psi) + wind_ne[0], speed * math.sin(psi) + wind_ne[1], sink]
    return NavEstimate(t_s=t, position_ned_m=np.array([n, e, -h], dtype=float),
                       velocity_ned_mps=np.array(vel),
                       quat_frd_to_ned=np.array([math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2)]),
                       rates_frd_radps=np.zeros(3), heading_rad=psi, covariance=np.eye(9))


def wind_estimate(t, wind_ne=HEADWIND_NE):
    return WindEstimate(t_s=t, wind_ned_mps=np.array([wind_ne[0], wind_ne[1], 0.0]),
                        airspeed_mps=15.7, covariance=np.eye(3) * 0.1, converged=True)


def on_line_state(params=PARAMS, **kw):
    fields = dict(started=True, phase='final_approach', on_final_line=True,
                  final_line_heading_rad=0.0, approach_heading_rad=0.0,
                  sink_var_m2ps2=GUSTY_VAR)
    fields.update(kw)
    return dataclasses.replace(guidance_init(MISSION, params, 0.0), **fields)


def flare_point_north_m():
    return pl.make_approach(MISSION, PARAMS, 0.0, HEADWIND_NE).flare_point_ne_m[0]


def step(state, along_m, height_m, psi=0.0, cross_m=0.0, t=0.0, params=PARAMS,
         wind_ne=HEADWIND_NE, speed=15.7):
    return guidance_step(state, nav(t, flare_point_north_m() - along_m, cross_m, height_m, psi,
                                    wind_ne=wind_ne, speed=speed),
                         wind_estimate(t), MISSION, params, t)


def height_for_glide(along_m, glide):
    """Height at which the glide needed to the flare point is ``glide``."""
    return MISSION.flare_height_m + along_m / glide


def straight_stretch(sink=3.74):
    """Ground length [m] and height [m] of the last crab_straight_s at the nominal brake,
    sinking at ``sink`` (the adapted sink rate)."""
    b = PARAMS.final_brake_sym_nominal
    t = PARAMS.crab_straight_s
    return (PARAMS.airspeed_at(b) - 7.0) * t, sink * t


# --- the mean glide of the crab -----------------------------------------------------------

def test_no_offset_is_the_straight_glide():
    b = 0.5
    straight = (PARAMS.airspeed_at(b) - 7.0) / PARAMS.sink_at(b)
    assert gd._crab_glide(PARAMS, b, 0.0, 80.0, -7.0) == pytest.approx(straight)


def test_the_glide_falls_with_the_offset_and_goes_backwards_into_a_strong_wind():
    offsets = np.radians([5, 20, 40, 60, 80])
    glides = [gd._crab_glide(PARAMS, 0.5, a, 80.0, -7.0) for a in offsets]
    assert all(g1 > g2 for g1, g2 in zip(glides, glides[1:]))
    # 80 deg off a 7 m/s wind across a 400 m corridor: the vehicle drifts back
    assert gd._crab_glide(PARAMS, 0.5, math.radians(80), 200.0, -7.0) < 0.0


def test_a_narrow_corridor_burns_less_the_reversals_take_a_larger_share():
    a = math.radians(50)
    wide = gd._crab_glide(PARAMS, 0.5, a, 200.0, -7.0)
    narrow = gd._crab_glide(PARAMS, 0.5, a, 20.0, -7.0)
    assert narrow > wide
    # the reversal through 2 x 50 deg flies along the line at v sin(a) / a on average
    v = PARAMS.airspeed_at(0.5)
    rev_only = (v * math.sin(a) / a - 7.0) / PARAMS.sink_at(0.5)
    assert wide < narrow < rev_only


# --- the law, one step -----------------------------------------------------------------------

def test_gusty_and_high_on_the_line_it_crabs_at_the_solved_offset():
    along = 800.0
    state, cmd, changes = step(on_line_state(), along, height_for_glide(along, 1.0))
    assert changes == ()
    assert state.status.startswith('final line, crab'), state.status
    b = pl.s_turn_brake(PARAMS, -7.0)
    assert cmd.brake_sym == b
    # left of nothing (on the line): the first leg goes right
    assert state.s_turn_sign == 1 and cmd.heading_demand_rad > 0.0
    offset = cmd.heading_demand_rad - pl.heading_for_course(0.0, PARAMS.airspeed_at(b),
                                                            HEADWIND_NE)
    hw = PARAMS.crab_half_width_turn_radii * R_M
    # aimed at the start of the last crab_straight_s (20 s) on the line at the nominal brake
    d_straight, h_straight = straight_stretch()
    required = (along - d_straight) / (height_for_glide(along, 1.0) - MISSION.flare_height_m
                                       - h_straight)
    assert gd._crab_glide(PARAMS, b, offset, hw, -7.0) == pytest.approx(required, abs=1e-3)
    assert 0.3 < offset < 1.2


def test_in_smooth_air_the_planned_s_turn_law_flies_unchanged():
    along, h = 800.0, height_for_glide(800.0, 1.0)
    smooth = on_line_state(sink_var_m2ps2=SMOOTH_VAR)
    s_crab, c_crab, _ = step(smooth, along, h)
    off = dataclasses.replace(PARAMS, final_crab=False)
    s_off, c_off, _ = step(on_line_state(params=off, sink_var_m2ps2=SMOOTH_VAR), along, h,
                           params=off)
    assert 'crab' not in s_crab.status
    assert (c_crab.turn_rate_demand_radps, c_crab.brake_sym, c_crab.heading_demand_rad) == \
        (c_off.turn_rate_demand_radps, c_off.brake_sym, c_off.heading_demand_rad)


def test_low_it_flies_the_line_with_the_brake_that_glides_flattest():
    along = 800.0
    state, cmd, _ = step(on_line_state(), along, height_for_glide(along, 2.6))
    assert state.status.startswith('final line, glide'), state.status
    assert cmd.brake_sym == 0.0 and state.s_turn_sign == 0


def test_close_to_the_ground_the_offset_is_what_can_still_be_turned_back():
    """60 m out, 25 s of descent left (the stretch's start is behind: the largest offset
    is wanted): at most 0.5 x 0.096 x (25 - 20) = 0.24 rad; 15 s left: none."""
    rate = PARAMS.plan_turn_rate_radps
    b = pl.s_turn_brake(PARAMS, -7.0)
    psi_line = pl.heading_for_course(0.0, PARAMS.airspeed_at(b), HEADWIND_NE)
    h = MISSION.flare_height_m + 25.0 * PARAMS.sink_at(0.0)
    state, cmd, _ = step(on_line_state(), 60.0, h)
    assert state.status.startswith('final line, crab'), state.status
    assert cmd.heading_demand_rad - psi_line == pytest.approx(0.5 * rate * 5.0, abs=1e-6)
    h = MISSION.flare_height_m + 15.0 * PARAMS.sink_at(0.0)
    state, cmd, _ = step(on_line_state(), 80.0, h)
    assert state.status.startswith('final line, glide'), state.status


def test_past_the_straight_stretch_with_height_to_spare_it_drifts_back_into_the_wind():
    """30 m before the flare point with 60 s of descent left, into 7 m/s: the stretch's
    start lies behind, the glide needed is negative, the crab flies its largest offset
    (in the narrowest corridor its mean glide is still a fifth of the brake's)."""
    h = MISSION.flare_height_m + 60.0 * PARAMS.sink_at(0.0)
    state, cmd, _ = step(on_line_state(), 30.0, h)
    assert state.status.startswith('final line, crab'), state.status
    b = pl.s_turn_brake(PARAMS, -7.0)
    offset = cmd.heading_demand_rad - pl.heading_for_course(0.0, PARAMS.airspeed_at(b),
                                                            HEADWIND_NE)
    assert offset == pytest.approx(PARAMS.s_turn_max_angle_rad)
    hw = max(0.3 * straight_stretch()[0], 10.0)
    steepest = pl.final_glide_brake(1.0, 0.0, HEADWIND_NE, PARAMS)[1]
    assert gd._crab_glide(PARAMS, b, offset, hw, -7.0) < 0.2 * steepest


def _steps_at_sink(state, along_m, height_m, sink, n):
    """``n`` steps of 0.25 s on from the state's last one, at one vertical speed (height
    held: one instant's law)."""
    t = state.t_last_s + 0.25
    for _ in range(n):
        state, cmd, _ = guidance_step(state, nav(t, flare_point_north_m() - along_m, 0.0,
                                                 height_m, 0.0, sink=sink),
                                      wind_estimate(t), MISSION, PARAMS, t)
        t += 0.25
    return state, cmd


def test_in_a_lasting_updraft_near_the_ground_the_fast_sink_leaves_time_to_crab():
    """15 s of descent left at the model's sink: no crab.  Sinking at 1 m/s for five
    crab_wind_time_s (a lasting updraft) leaves 56 s: the crab goes on; one sample of
    it (a gust) changes nothing."""
    h = MISSION.flare_height_m + 15.0 * PARAMS.sink_at(0.0)
    state, _, _ = step(on_line_state(), 30.0, h)
    assert state.status.startswith('final line, glide'), state.status
    state, _ = _steps_at_sink(on_line_state(), 30.0, h, 1.0, 1)
    assert state.status.startswith('final line, glide'), state.status
    n = int(5 * PARAMS.crab_wind_time_s / 0.25)
    state, _ = _steps_at_sink(on_line_state(), 30.0, h, 1.0, n)
    assert state.crab_sink_mps == pytest.approx(1.0, abs=0.05)
    assert state.status.startswith('final line, crab'), state.status


def test_one_gust_sample_does_not_swing_the_crab():
    """800 m out at a glide of 1.0 needed, after 10 s at the model's sink: one sample of
    8 m/s sink moves the offset by less than a degree (taken as it came, it moved the
    last stretch's height by 85 m)."""
    along, h = 800.0, height_for_glide(800.0, 1.0)
    n = int(2 * PARAMS.crab_wind_time_s / 0.25)
    state, cmd = _steps_at_sink(on_line_state(), along, h, 3.74, n)
    steady, _ = _steps_at_sink(state, along, h, 3.74, 1)
    gust, _ = _steps_at_sink(state, along, h, 8.0, 1)
    assert steady.status.startswith('final line, crab'), steady.status
    assert abs(gust.command.heading_demand_rad - steady.command.heading_demand_rad) \
        < math.radians(1.0)


def test_at_the_corridor_edge_it_reverses():
    along = 800.0
    hw = PARAMS.crab_half_width_turn_radii * R_M
    state, cmd, _ = step(on_line_state(s_turn_sign=1), along, height_for_glide(along, 1.0),
                         psi=0.6, cross_m=hw)
    assert state.s_turn_sign == -1 and cmd.heading_demand_rad < 0.0
    # inside the corridor the leg goes on
    state, cmd, _ = step(on_line_state(s_turn_sign=1), along, height_for_glide(along, 1.0),
                         psi=0.6, cross_m=0.2 * hw)
    assert state.s_turn_sign == 1 and cmd.heading_demand_rad > 0.0


WIDE = dataclasses.replace(PARAMS, crab_width_time_fraction=0.1)


def _reversal_cross_m(half_width_m, angle_rad):
    """Cross-track [m] at which the crab reverses in a corridor of ``half_width_m``."""
    return max(half_width_m - R_M * (1.0 - math.cos(angle_rad)), 0.5 * half_width_m)


def test_too_high_for_the_widest_offset_the_corridor_widens_with_the_time_left():
    """100 m out at 500 m (the stretch's start lies behind, into 7 m/s): the widest
    offset in the usual corridor (here 0.3 x the last stretch's length) still gains on
    it.  With crab_width_time_fraction 0.1 the leg goes on past the usual reversal to a
    tenth of the air path left before the last stretch; that corridor glides flatter."""
    along, h = 100.0, 500.0
    d_straight, h_straight = straight_stretch()
    hw = max(min(PARAMS.crab_half_width_turn_radii * R_M, 0.3 * max(along, d_straight)), 10.0)
    b = pl.s_turn_brake(PARAMS, -7.0)
    t_go = (h - MISSION.flare_height_m) / PARAMS.sink_at(0.0)
    wide_hw = min(WIDE.crab_max_half_width_turn_radii * R_M,
                  0.1 * PARAMS.airspeed_at(b) * (t_go - PARAMS.crab_straight_s))
    angle = PARAMS.s_turn_max_angle_rad
    required = (along - d_straight) / (h - MISSION.flare_height_m - h_straight)
    assert gd._crab_glide(PARAMS, b, angle, hw, -7.0) > required
    assert gd._crab_glide(PARAMS, b, angle, wide_hw, -7.0) < gd._crab_glide(
        PARAMS, b, angle, hw, -7.0)
    at_usual, at_wide = _reversal_cross_m(hw, angle), _reversal_cross_m(wide_hw, angle)
    assert at_wide > at_usual + 20.0
    kw = dict(psi=1.2, cross_m=0.5 * (at_usual + at_wide))
    usual, _, _ = step(on_line_state(s_turn_sign=1), along, h, **kw)
    widened, cmd, _ = step(on_line_state(WIDE, s_turn_sign=1), along, h, params=WIDE, **kw)
    assert usual.s_turn_sign == -1
    assert widened.s_turn_sign == 1 and cmd.heading_demand_rad > 0.0
    assert widened.status.startswith('final line, crab'), widened.status
    # the offset solved in the wider corridor glides as needed
    offset = cmd.heading_demand_rad - pl.heading_for_course(0.0, PARAMS.airspeed_at(b),
                                                            HEADWIND_NE)
    assert gd._crab_glide(PARAMS, b, offset, wide_hw, -7.0) == pytest.approx(required, abs=5e-3)
    edge, _, _ = step(on_line_state(WIDE, s_turn_sign=1), along, h, params=WIDE, psi=1.2,
                      cross_m=at_wide + 1.0)
    assert edge.s_turn_sign == -1


def test_where_the_usual_corridor_can_burn_it_the_corridor_stays():
    along = 800.0
    hw = PARAMS.crab_half_width_turn_radii * R_M
    state, _, _ = step(on_line_state(WIDE, s_turn_sign=1), along, height_for_glide(along, 1.0),
                       psi=0.6, cross_m=hw, params=WIDE)
    assert state.s_turn_sign == -1


RESERVE = dataclasses.replace(PARAMS, crab_reserve_sigmas=1.0)


def test_the_reserve_is_a_random_walk_of_the_gusts_over_the_time_left():
    state = on_line_state(RESERVE)
    t = 100.0 + RESERVE.crab_straight_s
    assert gd._crab_reserve_m(state, RESERVE, t) == pytest.approx(
        1.4 * math.sqrt(2.0 * RESERVE.crab_reserve_time_s * 100.0))
    assert gd._crab_reserve_m(state, RESERVE, RESERVE.crab_straight_s - 5.0) == 0.0
    assert gd._crab_reserve_m(on_line_state(), PARAMS, t) == 0.0


def test_with_a_reserve_the_crab_aims_higher_and_burns_less():
    """800 m out at a glide of 1.0 needed: aiming above the stretch's start by the
    reserve, the glide needed is flatter to burn: the offset is smaller."""
    along, h = 800.0, height_for_glide(800.0, 1.0)
    plain, c_plain, _ = step(on_line_state(), along, h)
    kept, c_kept, _ = step(on_line_state(RESERVE), along, h, params=RESERVE)
    assert plain.status.startswith('final line, crab') and kept.status.startswith(
        'final line, crab'), (plain.status, kept.status)
    assert 0.0 < c_kept.heading_demand_rad < c_plain.heading_demand_rad - 0.05
    # just steeper than the brake can glide the crab burns a little; keeping the
    # reserve it does not
    steepest = pl.final_glide_brake(1.0, 0.0, HEADWIND_NE, PARAMS)[1]
    d_straight, h_straight = straight_stretch()
    h = MISSION.flare_height_m + h_straight + (along - d_straight) / (0.95 * steepest)
    assert step(on_line_state(), along, h)[0].status.startswith('final line, crab')
    low, _, _ = step(on_line_state(RESERVE), along, h, params=RESERVE)
    assert low.status.startswith('final line, glide'), low.status


def test_the_fast_wind_follows_the_ground_velocity_not_the_lagging_estimate():
    """The filter says 7 m/s, the vehicle flies in 3 m/s (at the airspeed of the brake it
    was commanded): after five time constants the crab solves with 3 m/s (within 1 % of
    the 4 m/s step)."""
    along, h = 800.0, height_for_glide(800.0, 1.0)
    state = on_line_state()
    state, cmd, _ = step(state, along, h, wind_ne=(-3.0, 0.0))
    assert state.crab_wind_ne_mps == pytest.approx(HEADWIND_NE)
    dt = 0.25
    t = 0.0
    for _ in range(int(5 * PARAMS.crab_wind_time_s / dt)):
        t += dt
        state, cmd, _ = step(state, along, h, t=t, wind_ne=(-3.0, 0.0),
                             speed=PARAMS.airspeed_at(cmd.brake_sym))
    assert state.crab_wind_ne_mps[0] == pytest.approx(-3.0, abs=0.04)
    assert state.crab_wind_ne_mps[1] == pytest.approx(0.0, abs=0.04)


def test_crab_parameters_are_validated():
    for name, bad in [('crab_min_gust_sigma_mps', -0.1), ('crab_wind_time_s', 0.0),
                      ('crab_half_width_turn_radii', 0.0), ('crab_straight_s', -1.0),
                      ('gust_sigma_time_s', 0.0), ('crab_width_time_fraction', -0.1),
                      ('crab_width_time_fraction', 1.5),
                      ('crab_max_half_width_turn_radii', 0.0),
                      ('crab_reserve_sigmas', -1.0), ('crab_reserve_time_s', 0.0),
                      ('crab_calm_straight_s', -1.0)]:
        with pytest.raises(ParameterError, match=name):
            validate(dataclasses.replace(PARAMS, **{name: bad}))


def test_the_gust_level_is_measured_about_the_adapted_sink():
    """The vertical speed alternating 3.74 +- 1.5 m/s every step gives a sigma near 1.5 m/s
    once the variance's time constant has passed; a steady one stays near zero."""
    params = dataclasses.replace(PARAMS, adapt_glide=True)
    for amp, lo, hi in [(1.5, 1.2, 1.8), (0.0, 0.0, 0.1)]:
        state = on_line_state(params=params, sink_var_m2ps2=None)
        t = 0.0
        for k in range(int(3 * params.gust_sigma_time_s / 0.25)):
            t += 0.25
            sink = 3.74 + (amp if k % 2 else -amp)
            n = flare_point_north_m() - 5000.0
            state, _, _ = guidance_step(state, nav(t, n, 0.0, 3000.0, 0.0, sink=sink),
                                        wind_estimate(t), MISSION, params, t)
        assert lo <= math.sqrt(state.sink_var_m2ps2) <= hi


def test_in_gusty_air_the_racetrack_plans_with_the_sink_margin():
    """sigma 1.4 m/s on a 3.74 m/s sink with crab_gust_margin_sigmas 0.5: +0.19; smooth
    air, or without final_crab: the preset's margin (0)."""
    params = dataclasses.replace(PARAMS, adapt_glide=True)
    gusty = dataclasses.replace(on_line_state(params=params), sink_est_mps=3.74)
    assert gd._adapted(params, gusty).pattern_sink_margin == pytest.approx(0.5 * 1.4 / 3.74)
    smooth = dataclasses.replace(gusty, sink_var_m2ps2=SMOOTH_VAR)
    assert gd._adapted(params, smooth).pattern_sink_margin == 0.0
    off = dataclasses.replace(params, final_crab=False)
    assert gd._adapted(off, gusty).pattern_sink_margin == 0.0


# --- closed loop: the 3-DoF kinematic plant of kinematic_plant.py, with vertical gusts ------

def load(name):
    path = Path(__file__).with_name(f'{name}.py')
    spec = importlib.util.spec_from_file_location(f'_crab_{name}', path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


kp = load('kinematic_plant')

KP_MISSION = Mission(loiter_radius_m=220.0, final_approach_length_m=340.0, flare_height_m=7.5)


def _drop_params(crab: bool):
    """The racetrack with the S-turn figures the drop configuration gives a cargo canopy."""
    return kp.guidance_params_for(kp.GPDAS, terminal_pattern=True, final_crab=crab,
                                  s_turn_half_width_turn_radii=0.5,
                                  s_turn_min_distance_turn_radii=2.0, s_turn_room_turn_radii=2.0,
                                  entry_clearance_turn_radii=1.0, s_turn_trigger_ratio=1.03,
                                  commit_final_turn=True)


def _gusty_flight(crab: bool, seed):
    """1200 m south of the target at 1200 m, heading east; 7 m/s wind toward the east."""
    return kp.fly(kp.GPDAS, _drop_params(crab), KP_MISSION, (-1200.0, 0.0), 1200.0,
                  math.pi / 2, kp.steady_wind((0.0, 7.0)),
                  gust_down=None if seed is None else kp.vertical_gust(seed))


@pytest.fixture(scope='module')
def gusty_misses():
    out = {}
    for crab in (False, True):
        flights = [_gusty_flight(crab, seed) for seed in range(12)]
        assert all(f.landed for f in flights)
        out[crab] = [f.miss_m(KP_MISSION.target_ne_m) for f in flights]
    return out


def test_closed_loop_in_vertical_gusts_the_crab_lands_several_times_nearer(gusty_misses):
    """12 seeded gust histories: the planned S-turns (which stop four turn radii out) leave
    the vehicle to the gusts over the last kilometre; the crab re-solved every step
    lands within 30 m at the median, a third of the S-turns' median or less."""
    base, crab = gusty_misses[False], gusty_misses[True]
    assert statistics.median(crab) <= 30.0, crab
    assert statistics.median(crab) * 3.0 <= statistics.median(base), (crab, base)
    assert max(crab) <= 150.0, crab


def test_closed_loop_in_smooth_air_the_crab_stays_off():
    """Without gusts the gate keeps the planned law: the same touchdown to the millimetre."""
    base = _gusty_flight(False, None)
    crab = _gusty_flight(True, None)
    assert crab.touchdown_ne_m == pytest.approx(base.touchdown_ne_m, abs=1e-3)
    assert not any('crab' in s for s in crab.statuses)


# --- crab_when_close: calm air, too high and too close for S-turns ---------------------------

CALM_NE = (0.0, 0.0)
CLOSE = dataclasses.replace(PARAMS, crab_when_close=True, crab_calm_straight_s=6.0)


def _step_calm(params, along_m, height_m, wind_ne=CALM_NE, state=None):
    t = 0.0
    state = state or on_line_state(params, sink_var_m2ps2=SMOOTH_VAR)
    nav_now = nav(t, flare_point_north_m() - along_m, 0.0, height_m, 0.0, wind_ne=wind_ne)
    return guidance_step(state, nav_now, wind_estimate(t, wind_ne), MISSION, params, t)


def test_calm_too_high_and_too_close_for_s_turns_it_crabs_to_the_end():
    """In smooth, calm air 150 m out (inside the one turn radius where S-turns may not
    start) at a glide of 1.5 needed, the brakes-off glide 4.2: with the option the crab
    flies, its last stretch crab_calm_straight_s; without it the brake alone (long);
    in 5 m/s of wind the brake alone too (the last 20 s line up into the wind)."""
    along = 150.0
    assert along <= (PARAMS.s_turn_min_distance_turn_radii + PARAMS.s_turn_room_turn_radii) * R_M
    h = height_for_glide(along, 1.5)
    state, cmd, _ = _step_calm(CLOSE, along, h)
    assert state.close_crab and state.status.startswith('final line, crab'), state.status
    assert abs(cmd.heading_demand_rad) > 0.3
    off, _, _ = _step_calm(PARAMS, along, h)
    assert not off.close_crab and off.status.startswith('final line, glide'), off.status
    windy, _, _ = _step_calm(CLOSE, along, h, wind_ne=(-5.0, 0.0))
    assert not windy.close_crab and 'crab' not in windy.status, windy.status


def test_the_calm_crab_times_its_last_stretch_on_crab_calm_straight_s():
    """12 s of descent left: with a 6 s last stretch the crab still flies an offset (what
    the planned rate turns back in the 6 s between), with the gusty default of 20 s it
    would not."""
    h = MISSION.flare_height_m + 12.0 * PARAMS.sink_at(0.0)
    state, cmd, _ = _step_calm(CLOSE, 40.0, h)
    assert state.status.startswith('final line, crab'), state.status
    assert 0.0 < abs(cmd.heading_demand_rad) <= 0.5 * PARAMS.plan_turn_rate_radps * 6.0 + 1e-6
    twenty = dataclasses.replace(CLOSE, crab_calm_straight_s=20.0)
    state, _, _ = _step_calm(twenty, 40.0, h)
    assert 'crab' not in state.status.split(',')[1], state.status
