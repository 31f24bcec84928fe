"""Guidance flying the 3-DoF kinematic parafoil of ``kinematic_plant.py``: landing accuracy,
final heading, phase sequence, energy-management exit, mission change, bad inputs.

Vehicles: GPDAS-like (15.7 m/s, 3.74 m/s sink, 0.12 rad/s, turn lag 2 s) released 3 km
from the target at 1500 m; Snowflake-like (8.8 m/s, 4.45 m/s, 0.4 rad/s, lag 1 s)
released 500 m out at 300 m.  Brake lag 0.5 s; airspeed -30 % and sink +10 % at full
brake.  Guidance at 4 Hz, plant at 20 Hz, navigation and wind estimate exact.

In a 5 m/s wind the Snowflake from 500 m / 300 m can only reach the target from the
upwind side (into the wind it glides 0.85: 256 m), so its release points are within
60 deg of upwind; a release heading straight away from the target is also out of reach
(the turn costs more than the 40 m of excess), so its headings are within 90 deg.
"""
from __future__ import annotations

import dataclasses
import functools
import math
import statistics

import numpy as np
import pytest

import guidance_test_kinematic_plant as kp   # conftest.py loads it
from airdrop_gnc.guidance import PHASES, Mission
from airdrop_gnc.guidance import planner as pl

ACCURACY_M = 15.0
HEADING_TOL_DEG = 20.0
GPDAS_MISSION = Mission(loiter_radius_m=200.0, final_approach_length_m=300.0)
SNOW_MISSION = Mission(loiter_radius_m=40.0, final_approach_length_m=60.0)
HEADING_OFFSETS_DEG = (0, 90, 180, -90, 45, -135, 135, -45)
SNOW_HEADING_OFFSETS_DEG = (0, 90, -90, 45, -45, 30, -60, 60)
SNOW_UPWIND_OFFSETS_DEG = (0, 30, -30, 60, -60, 15, -45, 45)


def wind_from(speed_mps, from_deg):
    a = math.radians(from_deg)
    return (-speed_mps * math.cos(a), -speed_mps * math.sin(a))


@dataclasses.dataclass(frozen=True)
class Case:
    plant: object
    mission: Mission
    bearing_deg: float          # of the release point, seen from the target
    distance_m: float
    height_m: float
    heading_offset_deg: float   # release heading relative to pointing at the target
    wind_ne_mps: tuple[float, float]


def _cases(group):
    if group == 'gpdas_calm':
        return [Case(kp.GPDAS, GPDAS_MISSION, 45 * i, 3000, 1500, HEADING_OFFSETS_DEG[i],
                     (0.0, 0.0)) for i in range(8)]
    if group == 'gpdas_wind5':
        return [Case(kp.GPDAS, GPDAS_MISSION, 0, 3000, 1500, HEADING_OFFSETS_DEG[i],
                     wind_from(5.0, 45 * i)) for i in range(8)]
    if group == 'snowflake_calm':
        return [Case(kp.SNOWFLAKE, SNOW_MISSION, 45 * i, 500, 300, SNOW_HEADING_OFFSETS_DEG[i],
                     (0.0, 0.0)) for i in range(8)]
    if group == 'snowflake_wind5':
        return [Case(kp.SNOWFLAKE, SNOW_MISSION, 45 * i + SNOW_UPWIND_OFFSETS_DEG[i], 500, 300,
                     SNOW_HEADING_OFFSETS_DEG[i], wind_from(5.0, 45 * i)) for i in range(8)]
    if group == 'snowflake_close_calm':       # excess to burn: the Snowflake loiters too
        return [Case(kp.SNOWFLAKE, SNOW_MISSION, 90 * i, 150, 300, HEADING_OFFSETS_DEG[i],
                     (0.0, 0.0)) for i in range(4)]
    raise KeyError(group)


GROUPS = ('gpdas_calm', 'gpdas_wind5', 'snowflake_calm', 'snowflake_wind5',
          'snowflake_close_calm')


def fly_case(case: Case, racetrack: bool = False, **kw):
    b = math.radians(case.bearing_deg)
    tn, te = case.mission.target_ne_m
    start = (tn + case.distance_m * math.cos(b), te + case.distance_m * math.sin(b))
    heading = b + math.pi + math.radians(case.heading_offset_deg)
    params = dataclasses.replace(kp.guidance_params_for(case.plant), terminal_pattern=racetrack)
    flight = kp.fly(case.plant, params, case.mission, start, case.height_m, heading,
                    kp.steady_wind(case.wind_ne_mps), **kw)
    return flight, params


@functools.lru_cache(maxsize=None)
def flights(group):
    return [fly_case(c) + (c,) for c in _cases(group)]


def misses(group):
    return [f.miss_m(c.mission.target_ne_m) for f, _, c in flights(group)]


@pytest.mark.parametrize('group', GROUPS)
def test_lands_within_15_m(group):
    m = misses(group)
    assert all(f.landed for f, _, _ in flights(group))
    assert statistics.median(m) <= ACCURACY_M, m
    assert max(m) <= ACCURACY_M, m


@pytest.mark.parametrize('group', [g for g in GROUPS if 'wind' in g])
def test_final_heading_into_the_wind(group):
    for f, _, c in flights(group):
        into = math.atan2(-c.wind_ne_mps[1], -c.wind_ne_mps[0])
        err = math.degrees(abs(math.remainder(f.touchdown_heading_rad - into, 2 * math.pi)))
        assert err <= HEADING_TOL_DEG, (c, err)


@pytest.mark.parametrize('group', GROUPS)
def test_phases_in_order_each_with_a_time(group):
    for f, _, c in flights(group):
        idx = [PHASES.index(p) for p in f.phases]
        assert f.phases[0] == 'homing' and f.phases[-2:] == ['flare', 'landed'], f.phases
        assert idx == sorted(idx) and len(set(f.phases)) == len(f.phases), f.phases
        assert 'final_approach' in f.phases
        times = [ch.t_s for ch in f.changes]
        assert all(math.isfinite(t) for t in times) and times == sorted(times)
        if group.startswith('gpdas') or group == 'snowflake_close_calm':
            assert 'energy_management' in f.phases, (c, f.phases)


@pytest.mark.parametrize('group', GROUPS)
def test_energy_management_ends_at_a_feasible_height(group):
    """Leaving the loiter the plan matches the height left (the predicted need includes the
    arrival margin), and the prediction holds: where the final line is captured, the
    vehicle is on the nominal glide slope to within a few metres, rather high than low."""
    for f, params, c in flights(group):
        for i, ch in enumerate(f.changes):
            if ch.phase == 'final_approach' and f.changes[i - 1].phase == 'energy_management':
                st, h = f.change_states[i], f.change_heights_m[i]
                assert st.status.startswith('intercept') and 'matched' in st.status, st.status
                assert h >= st.height_needed_m - 0.5, (c, h, st.height_needed_m)
                k = next(j for j, s in enumerate(f.states) if s.on_final_line)
                ap = pl.make_approach(c.mission, params, f.states[k].final_line_heading_rad,
                                      c.wind_ne_mps)
                along = ap.along_to_flare_m(f.positions_ne_m[k])
                on_slope = c.mission.flare_height_m + ap.final_height_m(along)
                assert -4.0 <= f.heights_m[k] - on_slope <= 12.0, (c, f.heights_m[k], on_slope)


@pytest.mark.parametrize('group', GROUPS)
def test_flare_at_flare_height_and_landing_decision(group):
    for f, params, c in flights(group):
        i = f.phases.index('flare')
        h = f.change_heights_m[i]
        assert c.mission.flare_height_m - 2.0 <= h <= c.mission.flare_height_m
        t_flare = f.changes[i].t_s
        for cmd in f.commands:
            assert cmd.release_cluster == (cmd.t_s >= t_flare)


@pytest.mark.parametrize('group', GROUPS)
def test_commands_finite_and_within_limits(group):
    for f, params, _ in flights(group):
        for cmd in f.commands:
            assert math.isfinite(cmd.turn_rate_demand_radps) and math.isfinite(cmd.brake_sym)
            assert abs(cmd.turn_rate_demand_radps) <= params.turn_rate_limit_radps
            cap = 1.0 if cmd.phase in ('flare', 'landed') else params.brake_sym_max
            assert 0.0 <= cmd.brake_sym <= cap


def test_accuracy_summary(capsys):
    """Not an assertion beyond the others: prints median / worst miss per group (-s)."""
    with capsys.disabled():
        print()
        for g in GROUPS:
            m = misses(g)
            print(f'  {g:22s} median {statistics.median(m):5.1f} m  worst {max(m):5.1f} m  '
                  f'({len(m)} drops)')


@pytest.mark.parametrize('plant, mission, start, height, switch_s, new_target', [
    (kp.GPDAS, GPDAS_MISSION, (3000.0, 0.0), 1500.0, 120.0, (-600.0, 900.0)),
    (kp.SNOWFLAKE, SNOW_MISSION, (150.0, 0.0), 300.0, 12.0, (-120.0, 90.0)),
])
def test_a_new_target_mid_flight_is_flown_to(plant, mission, start, height, switch_s,
                                             new_target):
    new = dataclasses.replace(mission, target_ne_m=new_target, loiter_ne_m=new_target)
    params = kp.guidance_params_for(plant)
    f = kp.fly(plant, params, mission, start, height, math.pi,
               kp.steady_wind(wind_from(5.0, 250.0)),
               mission_at=lambda t: mission if t < switch_s else new)
    assert f.miss_m(new_target) <= ACCURACY_M, f.miss_m(new_target)
    switches = [c for c in f.changes if 'new mission' in c.reason]
    assert len(switches) == 1 and switches[0].phase == 'homing'
    assert switches[0].t_s == pytest.approx(switch_s, abs=0.3)


def test_bad_navigation_and_late_wind_estimate_still_land():
    """Navigation invalid for 3 s, NaN for 1 s and heading NaN once; the wind estimate
    converges only after 60 s: the last brake is held wings level, the drop still lands."""
    def fault(t, nav):
        if 150.0 <= t < 153.0:
            return dataclasses.replace(nav, valid=False)
        if 250.0 <= t < 251.0:
            return dataclasses.replace(nav, position_ned_m=np.full(3, np.nan))
        if abs(t - 300.0) < 0.1:
            return dataclasses.replace(nav, heading_rad=float('nan'))
        return nav

    case = _cases('gpdas_wind5')[2]
    f, params = fly_case(case, nav_fault=fault, wind_converged_after_s=60.0)
    assert f.miss_m(case.mission.target_ne_m) <= ACCURACY_M
    held = [(c, s) for c, s in zip(f.commands, f.statuses) if 'nav invalid' in s]
    assert len(held) >= 16
    for cmd, _ in held:
        assert cmd.turn_rate_demand_radps == 0.0
    by_t = {round(c.t_s * 4): c for c in f.commands}
    assert by_t[round(151.0 * 4)].brake_sym == by_t[round(149.75 * 4)].brake_sym
    assert any('wind not converged' in s for s in f.statuses[:200])


# --- robustness: the plant is not what the planner assumes; navigation is noisy -----------

GPDAS_WORSE = dataclasses.replace(kp.GPDAS, sink_rate_mps=3.74 * 1.05,
                                  airspeed_mps=15.7 * 0.97, turn_lag_s=2.5)


@pytest.mark.parametrize('wind_from_deg', [
    None, 0, 90, 270,
    pytest.param(180, marks=pytest.mark.xfail(strict=True, reason=(
        'known limitation: released downwind, the vehicle homes up the final line and '
        'passes the entry with an excess too large for brake and S-turns but too small '
        'for the loop back from the loiter; with an 8 % worse glide than planned it lands '
        '~120 m short (the matched plant lands within 2 m)'))),
])
def test_glide_8_percent_worse_than_planned(wind_from_deg):
    """Planner told 15.7 m/s / 3.74 m/s / lag 1.5 s; the plant flies 15.23 / 3.93 / 2.5 s.
    The glide adaptation and the final-leg glide trim make up for it."""
    wind = (0.0, 0.0) if wind_from_deg is None else wind_from(5.0, wind_from_deg)
    case = Case(GPDAS_WORSE, GPDAS_MISSION, 0, 3000, 1500, 0, wind)
    params = kp.guidance_params_for(kp.GPDAS)          # the nominal figures
    f = kp.fly(GPDAS_WORSE, params, case.mission, (3000.0, 0.0), 1500.0, math.pi,
               kp.steady_wind(wind))
    assert f.miss_m(case.mission.target_ne_m) <= ACCURACY_M


@pytest.mark.parametrize('group', ['gpdas_wind5', 'snowflake_wind5'])
def test_noisy_navigation(group):
    """Position noise 1.5 m (horizontal) / 1 m (vertical), velocity 0.1 m/s, heading 1 deg,
    yaw rate 0.01 rad/s, white at 4 Hz, on every other case of the group."""
    rng = np.random.default_rng(3)

    def noisy(t, nav):
        return dataclasses.replace(
            nav, position_ned_m=nav.position_ned_m + rng.normal(0.0, [1.5, 1.5, 1.0]),
            velocity_ned_mps=nav.velocity_ned_mps + rng.normal(0.0, 0.1, 3),
            heading_rad=nav.heading_rad + rng.normal(0.0, math.radians(1.0)),
            rates_frd_radps=nav.rates_frd_radps + rng.normal(0.0, 0.01, 3))

    for case in _cases(group)[::2]:
        f, params = fly_case(case, nav_fault=noisy)
        assert f.miss_m(case.mission.target_ne_m) <= ACCURACY_M
        assert all(abs(c.turn_rate_demand_radps) <= params.turn_rate_limit_radps
                   for c in f.commands)


def log_shear(speed_mps, from_deg, ref_height_m=300.0, z0_m=0.05):
    """Log-law wind: ``speed_mps`` at ``ref_height_m`` and above, falling to 0 at z0."""
    wn, we = wind_from(speed_mps, from_deg)

    def wind(height_m):
        k = min(1.0, max(0.0, math.log(max(height_m, z0_m) / z0_m)
                         / math.log(ref_height_m / z0_m)))
        return (k * wn, k * we)
    return wind


@pytest.mark.parametrize('plant, mission, distance, height', [
    (kp.GPDAS, GPDAS_MISSION, 3000.0, 1500.0),
    (kp.SNOWFLAKE, SNOW_MISSION, 500.0, 300.0),
])
@pytest.mark.parametrize('wind_from_deg', [0, 90, 180, 270])
def test_log_wind_shear(plant, mission, distance, height, wind_from_deg):
    """The estimate is the wind at the present height (5 m/s above 300 m, less below):
    the plan assumes it holds all the way down; the final-leg trim takes up the rest."""
    b = math.radians(wind_from_deg)                  # released upwind
    params = kp.guidance_params_for(plant)
    f = kp.fly(plant, params, mission, (distance * math.cos(b), distance * math.sin(b)),
               height, b + math.pi, log_shear(5.0, wind_from_deg))
    assert f.miss_m(mission.target_ne_m) <= ACCURACY_M


# --- energy management on the racetrack (terminal_pattern) ---------------------------------
# The same releases; and GPDAS releases 600 m out with 1500 m and 2500 m to burn, which take
# 360s on the downwind leg and passes over the target before the turn final.  Measured
# when written: every landing of the groups within 1.6 m (Snowflake close-in: 10 m), the
# high ones within 1.6 m.

@functools.lru_cache(maxsize=None)
def racetrack_flights(group):
    return [fly_case(c, racetrack=True) + (c,) for c in _cases(group)]


HIGH_CASES = [Case(kp.GPDAS, GPDAS_MISSION, 30, 600, h, 0, w)
              for h in (1500.0, 2500.0) for w in ((0.0, 0.0), wind_from(5.0, 200.0))]


@functools.lru_cache(maxsize=None)
def racetrack_high_flights():
    return tuple(fly_case(c, racetrack=True) + (c,) for c in HIGH_CASES)


@pytest.mark.parametrize('group', GROUPS)
def test_racetrack_lands_within_15_m(group):
    m = [f.miss_m(c.mission.target_ne_m) for f, _, c in racetrack_flights(group)]
    assert all(f.landed for f, _, _ in racetrack_flights(group))
    assert max(m) <= ACCURACY_M, m


@pytest.mark.parametrize('group', GROUPS)
def test_racetrack_manages_the_energy_then_one_turn_final(group):
    for f, _, c in racetrack_flights(group):
        assert f.phases[0] == 'homing' and f.phases[-2:] == ['flare', 'landed'], f.phases
        assert len(set(f.phases)) == len(f.phases), f.phases
        if 'energy_management' in f.phases:
            i = f.phases.index('energy_management')
            assert 'racetrack' in f.changes[i].reason, f.changes[i].reason
            assert not any(s.status.startswith('loiter') for s in f.states)
        if 'wind' in group:
            into = math.atan2(-c.wind_ne_mps[1], -c.wind_ne_mps[0])
            err = math.degrees(abs(math.remainder(f.touchdown_heading_rad - into, 2 * math.pi)))
            assert err <= HEADING_TOL_DEG, (c, err)


def _racetrack_burns(f):
    """(passes over the target, 360s on the downwind leg) of a flight."""
    passes = sum(1 for a, b in zip(f.states, f.states[1:])
                 if not a.pattern_pass and b.pattern_pass)
    orbits = sum(1 for a, b in zip(f.states, f.states[1:])
                 if a.loop_left_rad is None and b.loop_left_rad is not None
                 and b.phase == 'energy_management')
    return passes, orbits


def test_racetrack_burns_a_large_excess_on_the_leg_and_over_the_target():
    """1500 m and 2500 m from 600 m out: the excess goes in 360s on the downwind leg
    and, in the wind (where a 360 drifts the leg 370 m farther out), passes over the
    target; more of them from 2500 m.  Then one turn final onto a final leg of less
    than twice the mission's 300 m, and the landing within 2 m; every command finite
    and within its limits.  (Measured: calm 4 and 8 360s; wind 1 pass + 1 360 and
    2 + 2; final legs 387-611 m.)"""
    burns = {}
    for f, params, c in racetrack_high_flights():
        passes, orbits = _racetrack_burns(f)
        burns[(c.height_m, c.wind_ne_mps)] = passes + orbits
        if c.wind_ne_mps != (0.0, 0.0):
            assert passes >= 1, (c, passes, orbits)
        assert f.phases.count('final_approach') == 1, f.phases
        k = next(j for j, s in enumerate(f.states) if s.on_final_line)
        assert f.states[k].final_length_m <= 2.0 * c.mission.final_approach_length_m + 50.0
        assert f.miss_m(c.mission.target_ne_m) <= 2.0, (c, f.miss_m(c.mission.target_ne_m))
        for cmd in f.commands:
            assert math.isfinite(cmd.turn_rate_demand_radps) and math.isfinite(cmd.brake_sym)
            assert abs(cmd.turn_rate_demand_radps) <= params.turn_rate_limit_radps
            cap = 1.0 if cmd.phase in ('flare', 'landed') else params.brake_sym_max
            assert 0.0 <= cmd.brake_sym <= cap
    for wind in {w for _, w in burns}:
        assert 1 <= burns[(1500.0, wind)] < burns[(2500.0, wind)], burns
