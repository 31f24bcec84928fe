"""The racetrack's geometry (``airdrop_gnc.guidance.pattern``): its downwind leg, the
height the turn final needs from a pose, the cost of one more circuit.

Final heading north through a target at the origin; GPDAS-like figures (15 m/s, 4 m/s
sink, planned turn rate 0.075 rad/s: radius 200 m).
"""
from __future__ import annotations

import dataclasses
import math

import pytest

from airdrop_gnc.guidance import Mission, GuidanceParams
from airdrop_gnc.guidance import pattern as pt
from airdrop_gnc.guidance import planner as pl

PARAMS = GuidanceParams(airspeed_mps=15.0, sink_rate_mps=4.0, max_turn_rate_radps=0.1,
                        turn_rate_limit_radps=0.1, plan_turn_fraction=0.75,
                        pattern_headwind_margin=0.0, arrival_height_margin_m=0.0)
R = PARAMS.turn_radius_m
MISSION = Mission(final_approach_length_m=300.0, flare_height_m=8.0)


def _approach(wind=(0.0, 0.0)):
    return pl.make_approach(MISSION, PARAMS, 0.0, wind)


def test_turn_radius_of_the_figures():
    assert R == pytest.approx(200.0)


def test_the_downwind_leg_lies_two_radii_beside_the_final_line():
    ap = _approach()
    fn, fe = ap.flare_point_ne_m
    assert pt.entry_ne_m(ap, PARAMS, +1) == pytest.approx((fn + R, fe + 2 * R))
    assert pt.entry_ne_m(ap, PARAMS, -1) == pytest.approx((fn + R, fe - 2 * R))
    assert pt.offset_from_leg_m(ap, PARAMS, +1, (-500.0, 2 * R)) == pytest.approx(0.0)
    assert pt.offset_from_leg_m(ap, PARAMS, -1, (-500.0, -2 * R - 30.0)) == pytest.approx(-30.0)


def test_the_leg_course_steers_back_onto_it():
    ap = _approach()
    assert pt.downwind_course_rad(ap, PARAMS, +1, (-500.0, 2 * R)) == pytest.approx(math.pi)
    # east of the leg (heading south): the course turns west, clockwise of south
    assert math.pi < pt.downwind_course_rad(ap, PARAMS, +1, (-500.0, 2 * R + 100.0)) \
        < 1.5 * math.pi
    assert 0.5 * math.pi < pt.downwind_course_rad(ap, PARAMS, +1, (-500.0, 2 * R - 100.0)) \
        < math.pi


def test_on_leg_needs_position_and_heading():
    ap = _approach()
    assert pt.on_leg(ap, PARAMS, +1, (-500.0, 2 * R + 50.0), math.pi + 0.3)
    assert not pt.on_leg(ap, PARAMS, +1, (-500.0, 2 * R + 150.0), math.pi)
    assert not pt.on_leg(ap, PARAMS, +1, (-500.0, 2 * R), 0.0)
    assert not pt.on_leg(ap, PARAMS, -1, (-500.0, 2 * R), math.pi)


def test_turn_final_from_the_leg_in_still_air_is_a_half_circle():
    """From the leg a clockwise half circle ends on the line at the same distance out:
    the need is its sink plus the final leg's from there."""
    ap = _approach()
    along = 700.0
    pose = (ap.flare_point_ne_m[0] - along, 2 * R, math.pi)
    need = pt.turn_final_need(ap, PARAMS, +1, pose, (0.0, 0.0))
    t_turn = math.pi / PARAMS.plan_turn_rate_radps
    assert need.turn_time_s == pytest.approx(t_turn)
    assert need.along_end_m == pytest.approx(along)
    assert need.height_needed_m == pytest.approx(
        MISSION.flare_height_m + ap.final_height_m(along) + PARAMS.sink_rate_mps * t_turn)


def test_the_wind_carries_the_turn_and_the_margin_raises_the_need():
    """A 5 m/s wind from the north (the final is into it) drifts the turn 5 m/s x its
    duration farther out; a headwind margin of 0.2 plans the final leg 1 m/s slower."""
    wind = (-5.0, 0.0)
    ap = _approach(wind)
    along = 700.0
    pose = (ap.flare_point_ne_m[0] - along, 2 * R, math.pi)
    need = pt.turn_final_need(ap, PARAMS, +1, pose, wind)
    assert need.along_end_m == pytest.approx(along + 5.0 * need.turn_time_s)
    margin = dataclasses.replace(PARAMS, pattern_headwind_margin=0.2)
    more = pt.turn_final_need(ap, margin, +1, pose, wind)
    end = need.along_end_m
    assert more.height_needed_m - need.height_needed_m == pytest.approx(
        ap.sink_final_mps * end / (ap.ground_speed_final_mps - 1.0) - ap.final_height_m(end))
    assert pt.final_height_m(ap, margin, end, (0.0, 0.0)) == pytest.approx(ap.final_height_m(end))


def test_the_sink_margin_raises_the_turn_and_the_final_leg_alike():
    """A sink margin of 0.5 plans the turn's sink and the final leg's 1.5 times."""
    ap = _approach()
    along = 700.0
    pose = (ap.flare_point_ne_m[0] - along, 2 * R, math.pi)
    need = pt.turn_final_need(ap, PARAMS, +1, pose, (0.0, 0.0))
    more = pt.turn_final_need(ap, dataclasses.replace(PARAMS, pattern_sink_margin=0.5), +1,
                              pose, (0.0, 0.0))
    planned = need.height_needed_m - MISSION.flare_height_m
    assert more.height_needed_m - MISSION.flare_height_m == pytest.approx(1.5 * planned)


def test_a_heading_off_the_leg_adds_the_rest_of_the_turn():
    ap = _approach()
    pose = (ap.flare_point_ne_m[0] - 700.0, 2 * R, math.pi)
    on = pt.turn_final_need(ap, PARAMS, +1, pose, (0.0, 0.0))
    turned_away = pt.turn_final_need(ap, PARAMS, +1, pose[:2] + (math.pi - 0.5,), (0.0, 0.0))
    assert turned_away.turn_time_s == pytest.approx(
        on.turn_time_s + 0.5 / PARAMS.plan_turn_rate_radps)


def test_a_circuit_costs_more_into_a_stronger_wind_and_from_farther_out():
    ap = _approach()
    calm = pt.circuit_height_m(ap, PARAMS, 600.0, (0.0, 0.0))
    legs = 2.0 * (600.0 + R) / 15.0
    assert calm == pytest.approx(4.0 * (legs + 2.0 * math.pi / PARAMS.plan_turn_rate_radps))
    assert pt.circuit_height_m(ap, PARAMS, 900.0, (0.0, 0.0)) > calm
    windy = pl.make_approach(MISSION, PARAMS, 0.0, (-8.0, 0.0))
    assert pt.circuit_height_m(windy, PARAMS, 600.0, (-8.0, 0.0)) > calm


def test_joining_the_leg_needs_more_than_turning_final_from_it():
    ap = _approach()
    leg_start = pt.entry_ne_m(ap, PARAMS, +1) + (math.pi,)
    from_leg = pt.turn_final_need(ap, PARAMS, +1, leg_start, (0.0, 0.0))
    off = pt.join_need_m(ap, PARAMS, +1, (0.0, -300.0, 0.5 * math.pi), 0.0, (0.0, 0.0))
    assert off > from_leg.height_needed_m
