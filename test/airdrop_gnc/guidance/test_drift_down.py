"""The drift-down approach (``drift_down``), for a wind near the airspeed: hold station
where the last seconds into the wind start, then fly them onto the target.

The pure law is flown closed-loop in the ground frame by a point-mass canopy whose
heading follows the demand at a limited turn rate: it must reach its station and stay
near it in a wind weaker and one stronger than the airspeed.  Guidance must engage it
only in gusty air on a wind of at least ``drift_down_wind_ratio`` of the airspeed.
"""
from __future__ import annotations

import dataclasses
import math
import re

import numpy as np
import pytest

from airdrop_gnc.guidance import GuidanceParams, Mission, guidance_init, guidance_step
from airdrop_gnc.guidance import drift_down as dd
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate
from airdrop_sim.params_io import ParameterError, validate

AIRSPEED = 7.8        # snowflake-class [m/s]
TURN_RATE = 0.22      # its planned turn rate [rad/s]
UPWIND = -math.pi / 2  # wind from the west blows east: into the wind is heading west


def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi


def test_the_station_is_where_the_final_into_the_wind_starts():
    # 5 m/s from the west, 10 s into it at 7.8 m/s: 28 m made good upwind
    n, e = dd.station_ne_m((0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, 10.0)
    assert (n, e) == pytest.approx((0.0, 28.0))
    # 9 m/s: it drifts back 12 m during them
    assert dd.station_ne_m((0.0, 0.0), (0.0, 9.0), AIRSPEED, UPWIND, 10.0)[1] == \
        pytest.approx(-12.0)


def test_on_station_it_crabs_off_the_wind_by_acos_wind_over_airspeed():
    d = dd.hold_demand((0.0, 0.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, 1, 8.0, 35.0)
    assert d.offset_rad == pytest.approx(math.acos(5.0 / AIRSPEED))
    assert d.heading_rad == pytest.approx(UPWIND + d.offset_rad)     # right of into-wind
    assert d.side == 1 and d.station_error_m == 0.0
    left = dd.hold_demand((0.0, 0.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, -1, 8.0, 35.0)
    assert left.heading_rad == pytest.approx(UPWIND - d.offset_rad)


def test_the_weave_swaps_side_beyond_the_half_width():
    # heading west, right of the needed air velocity is north: 40 m north of the station
    # on the right side it swaps; 20 m north it does not; 40 m south on the left it swaps
    assert dd.hold_demand((40.0, 0.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, 1, 8.0, 35.0).side == -1
    assert dd.hold_demand((20.0, 0.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, 1, 8.0, 35.0).side == 1
    assert dd.hold_demand((-40.0, 0.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, -1,
                          8.0, 35.0).side == 1


def test_in_a_wind_stronger_than_the_airspeed_it_heads_for_the_nearest_ground_velocity():
    d = dd.hold_demand((0.0, 10.0), (0.0, 0.0), (0.0, 9.0), AIRSPEED, UPWIND, 1, 8.0, 35.0)
    assert d.offset_rad == pytest.approx(0.0, abs=1e-12)
    assert d.heading_rad == pytest.approx(UPWIND)
    # pinned 80 m north of the station: it gives up ground downwind to close it
    d = dd.hold_demand((80.0, 0.0), (0.0, 0.0), (0.0, 9.0), AIRSPEED, UPWIND, 1, 8.0, 35.0)
    assert d.heading_rad == pytest.approx(math.atan2(-9.0, -10.0))


def fly_hold(start_ne, wind_ne, seconds, psi=0.0, dt=0.1, max_offset=math.pi,
             cap_within=math.inf, east=None):
    """Ground-frame closed loop; returns the distances from the station over time (and
    appends the east positions to ``east``)."""
    pos = np.array(start_ne, dtype=float)
    side = 1
    station = (0.0, 0.0)
    dist = []
    for _ in range(int(seconds / dt)):
        d = dd.hold_demand(pos, station, wind_ne, AIRSPEED, UPWIND, side, 8.0, 35.0,
                           max_offset, cap_within)
        side = d.side
        err = wrap(d.heading_rad - psi)
        psi += max(-TURN_RATE * dt, min(TURN_RATE * dt, 1.5 * err * dt))
        pos += dt * (AIRSPEED * np.array([math.cos(psi), math.sin(psi)]) + wind_ne)
        dist.append(math.hypot(*pos))
        if east is not None:
            east.append(pos[1])
    return np.array(dist)


def test_flown_it_reaches_its_station_and_weaves_about_it():
    """From 600 m downwind in 5 m/s: within reach after 300 s, and from then on it stays
    within twice the half-width plus the reversals' overshoot at 0.22 rad/s (a law that
    turned through downwind looped, 110 m away)."""
    dist = fly_hold((0.0, 600.0), np.array([0.0, 5.0]), 600.0)
    held = dist[3000:]
    assert held.max() < 2.0 * 35.0 + 15.0
    assert np.median(held) < 45.0


def test_flown_in_a_wind_above_the_airspeed_it_loses_only_the_difference():
    """9 m/s on 7.8 m/s from on station: after 60 s it is 1.2 m/s x 60 s = 72 m back,
    no more (straight into the wind the whole time)."""
    dist = fly_hold((0.0, 0.0), np.array([0.0, 9.0]), 60.0, psi=UPWIND)
    assert dist[-1] == pytest.approx(1.2 * 60.0, rel=0.1)


def test_near_its_station_the_hold_is_never_faster_downwind_than_the_wind():
    # 60 m upwind (west) of the station in 5 m/s: closing in 8 s wants 7.5 m/s downwind,
    # 2.5 m/s more than the wind: past across the wind uncapped, across it capped
    free = dd.hold_demand((0.0, -60.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, 1, 8.0, 35.0)
    assert free.offset_rad > math.pi / 2
    capped = dd.hold_demand((0.0, -60.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, 1, 8.0,
                            35.0, math.pi / 2, 200.0)
    assert capped.offset_rad == pytest.approx(math.pi / 2)
    assert capped.heading_rad == pytest.approx(UPWIND + math.pi / 2)
    # out of reach (300 m upwind wants 37.5 m/s): capped too ...
    far = dd.hold_demand((0.0, -300.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, 1, 8.0,
                         35.0, math.pi / 2)
    assert far.offset_rad == pytest.approx(math.pi / 2)
    # ... unless the station is farther downwind than cap_within: then straight downwind
    far = dd.hold_demand((0.0, -300.0), (0.0, 0.0), (0.0, 5.0), AIRSPEED, UPWIND, 1, 8.0,
                         35.0, math.pi / 2, 200.0)
    assert far.heading_rad == pytest.approx(math.pi / 2)


@pytest.mark.parametrize('wind', [1.0, 4.0, 7.0])
def test_the_landing_cone_widens_to_the_still_air_ground_speed(wind):
    cone = dd.landing_cone_rad(wind, AIRSPEED, 1.0, 0.3)
    # at its edge the ground speed is the airspeed: |va u - w| = va
    edge = math.hypot(AIRSPEED * math.cos(cone) - wind, AIRSPEED * math.sin(cone))
    assert edge == pytest.approx(AIRSPEED)
    assert cone == pytest.approx(math.acos(wind / (2.0 * AIRSPEED)))
    assert dd.landing_cone_rad(wind, AIRSPEED, 0.0, 0.3) == 0.3     # ratio 0: the cone only
    # a ratio whose cone is narrower than the minimum keeps the minimum
    assert dd.landing_cone_rad(wind, AIRSPEED, 0.2, 0.3) == 0.3


def test_in_still_air_the_landing_cone_is_all_or_the_minimum():
    assert dd.landing_cone_rad(0.0, AIRSPEED, 1.0, 0.3) == math.pi
    assert dd.landing_cone_rad(0.0, AIRSPEED, 0.9, 0.3) == 0.3


def test_the_final_heading_is_the_best_within_the_cone():
    # 20 s to go, 5 m/s from the west: heading west lands 56 m west: a target there is hit
    psi, miss = dd.final_heading_rad((0.0, 0.0), (0.0, -56.0), (0.0, 5.0), AIRSPEED, 20.0,
                                     UPWIND, 0.6)
    assert psi == pytest.approx(UPWIND) and miss == pytest.approx(0.0, abs=1e-6)
    # a target far to the north: the cone's northern edge, the miss what it leaves
    psi, miss = dd.final_heading_rad((0.0, 0.0), (500.0, -56.0), (0.0, 5.0), AIRSPEED, 20.0,
                                     UPWIND, 0.6)
    assert psi == pytest.approx(UPWIND + 0.6)
    north = AIRSPEED * math.cos(UPWIND + 0.6) * 20.0
    east = (AIRSPEED * math.sin(UPWIND + 0.6) + 5.0) * 20.0
    assert miss == pytest.approx(math.hypot(500.0 - north, -56.0 - east))


# --- guidance: when it engages ------------------------------------------------------------

PARAMS = GuidanceParams(adapt_glide=False, airspeed_mps=AIRSPEED, sink_rate_mps=4.6,
                        max_turn_rate_radps=0.28, turn_rate_limit_radps=0.28,
                        drift_down_wind_ratio=0.7)
MISSION = Mission(loiter_radius_m=50.0, final_approach_length_m=100.0, flare_height_m=9.0)


def nav(t, n, e, h, psi, wind_ne, sink=4.6):
    vel = [AIRSPEED * math.cos(psi) + wind_ne[0], AIRSPEED * math.sin(psi) + wind_ne[1], sink]
    return NavEstimate(t_s=t, position_ned_m=np.array([n, e, -h], dtype=float),
                       velocity_ned_mps=np.array(vel),
                       quat_frd_to_ned=np.array([math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2)]),
                       rates_frd_radps=np.zeros(3), heading_rad=psi, covariance=np.eye(9))


def wind_estimate(t, wind_ne):
    return WindEstimate(t_s=t, wind_ned_mps=np.array([wind_ne[0], wind_ne[1], 0.0]),
                        airspeed_mps=AIRSPEED, covariance=np.eye(3) * 0.1, converged=True)


def fly(params, wind_ne, sink_var, steps=8):
    state = dataclasses.replace(guidance_init(MISSION, params, 0.0), started=True,
                                sink_var_m2ps2=sink_var)
    changes = []
    for k in range(steps):
        t = 0.25 * (k + 1)
        state, cmd, ch = guidance_step(state, nav(t, 0.0, -1200.0, 1000.0, math.pi / 2, wind_ne),
                                       wind_estimate(t, wind_ne), MISSION, params, t)
        changes.extend(ch)
    return state, cmd, changes


@pytest.mark.parametrize('wind_ne, sigma, engaged', [
    ((0.0, 7.0), 1.4, True),      # 0.9 of the airspeed, gusty
    ((0.0, 7.0), 0.6, True),      # light turbulence: under the crab's gate, over this one
    ((0.0, 7.0), 0.3, False),     # the top of smooth air: the pattern
    ((0.0, 7.0), 0.1, False),     # smooth air: the pattern
    ((0.0, 4.0), 1.4, False),     # 0.5 of the airspeed: the pattern
])
def test_it_engages_in_gusty_air_on_a_wind_near_the_airspeed(wind_ne, sigma, engaged):
    state, cmd, changes = fly(PARAMS, wind_ne, sigma ** 2)
    assert state.drift_down is engaged
    if engaged:
        assert state.phase == 'energy_management'      # 1000 m up: the hold
        assert any('drift-down' in c.reason for c in changes)
        assert 'drift-down' in state.status
        assert cmd.heading_demand_rad is not None and cmd.brake_sym == 0.0
    off, _, _ = fly(dataclasses.replace(PARAMS, drift_down_wind_ratio=0.0), wind_ne, sigma ** 2)
    assert off.drift_down is False


@pytest.mark.parametrize('wind_mps, engaged', [(4.0, True), (3.3, True), (3.0, False)])
def test_a_lower_wind_ratio_engages_it_on_a_lighter_wind(wind_mps, engaged):
    # ratio 0.4 of 7.8 m/s: from 3.12 m/s of (gusty) wind
    state, _, _ = fly(dataclasses.replace(PARAMS, drift_down_wind_ratio=0.4),
                      (0.0, wind_mps), 1.4 ** 2)
    assert state.drift_down is engaged


def test_a_gust_of_the_wind_near_the_airspeed_does_not_engage_it():
    """A 4 m/s wind (0.5 of the airspeed, its 30-s low-pass) gusting to 7 m/s for 2 s:
    the pattern goes on; the same 7 m/s held long enough for the low-pass engages it."""
    state = dataclasses.replace(guidance_init(MISSION, PARAMS, 0.0), started=True,
                                sink_var_m2ps2=1.4 ** 2, wind_mean_ne_mps=(0.0, 4.0))
    t = 0.0
    for wind_ne, steps in (((0.0, 4.0), 4), ((0.0, 7.0), 8)):
        for _ in range(steps):
            t += 0.25
            state, _, _ = guidance_step(state, nav(t, 0.0, -1200.0, 1000.0, math.pi / 2,
                                                   wind_ne),
                                        wind_estimate(t, wind_ne), MISSION, PARAMS, t)
    assert not state.drift_down, state.status
    while t < 120.0 and not state.drift_down:
        t += 0.25
        state, _, _ = guidance_step(state, nav(t, 0.0, -1200.0, 1000.0, math.pi / 2,
                                               (0.0, 7.0)),
                                    wind_estimate(t, (0.0, 7.0)), MISSION, PARAMS, t)
    # 4 -> 7 m/s through a 30-s first-order lag reaches 0.7 x 7.8 = 5.46 m/s after ~21 s
    assert state.drift_down and 15.0 < t < 30.0, t


def test_the_hold_is_the_energy_management_and_the_last_seconds_the_final():
    """Descending through the final's 15 s the phase goes energy_management ->
    final_approach, logged with the time to go, the height and the predicted miss; an
    updraft that gives back more than 15 s returns it to the hold, logged too."""
    state = dataclasses.replace(guidance_init(MISSION, PARAMS, 0.0), started=True,
                                sink_var_m2ps2=1.4 ** 2)
    changes, t = [], 0.0
    # 300 m downwind of the target in 7 m/s; down through 78 m (15 s at 4.6 m/s above the
    # 9-m flare), a 3-s updraft of 3 m/s at 70 m, then on down
    for h, sink in [(300.0, 4.6)] * 8 + [(h, 4.6) for h in range(200, 70, -5)] \
            + [(70.0, -3.0)] * 12 + [(h, 4.6) for h in range(70, 20, -4)]:
        t += 0.25
        state, cmd, ch = guidance_step(state, nav(t, 0.0, 300.0, h, UPWIND, (0.0, 7.0), sink),
                                       wind_estimate(t, (0.0, 7.0)), MISSION, PARAMS, t)
        changes.extend(ch)
        assert cmd.phase == state.phase
    phases = [c.phase for c in changes]
    assert phases[:3] == ['energy_management', 'final_approach', 'energy_management'], phases
    assert phases[-1] == 'final_approach'
    to_final = [c for c in changes if c.phase == 'final_approach'][0]
    assert re.search(r'drift-down: \d+\.\d s to go at \d+ m: final into the wind, '
                     r'\d+ m predicted miss', to_final.reason), to_final.reason
    back = changes[2]
    assert 'to go again' in back.reason and 'holding station' in back.reason, back.reason
    assert to_final.t_s < back.t_s < changes[3].t_s


def final_offset(params, north_m, wind_ne=(0.0, 7.0), height_m=50.0):
    """Heading demand's offset from into the wind [rad] in the drift-down final (50 m up:
    9 s to go), ``north_m`` north of the target's upwind line."""
    state = dataclasses.replace(guidance_init(MISSION, params, 0.0), started=True,
                                sink_var_m2ps2=1.4 ** 2)
    for k in range(4):
        t = 0.25 * (k + 1)
        state, cmd, _ = guidance_step(state, nav(t, north_m, 0.0, height_m, UPWIND, wind_ne),
                                      wind_estimate(t, wind_ne), MISSION, params, t)
    assert state.drift_down and 'final into the wind' in state.status, state.status
    return abs(wrap(cmd.heading_demand_rad - UPWIND))


def test_the_final_aims_upwind_of_the_target_by_a_bias_that_ends_at_touchdown():
    # 40 m north of the target, 9 s to go in 7 m/s: it turns south-west onto it; aimed
    # 20 m x 9/15 further upwind, it turns less far off the wind
    plain = final_offset(PARAMS, 40.0)
    biased = final_offset(dataclasses.replace(PARAMS, drift_down_final_bias_m=20.0), 40.0)
    assert 0.3 < plain < PARAMS.drift_down_final_cone_rad - 0.1
    assert biased < plain - 0.05


def test_the_final_may_turn_as_far_off_the_wind_as_a_still_air_landing_allows():
    # 100 m north of the target in 5.6 m/s: the 0.8-rad cone holds it at its edge; the
    # still-air ground speed rule lets it turn up to acos(5.6 / 15.6) = 1.20 rad
    narrow = final_offset(PARAMS, 100.0, wind_ne=(0.0, 5.6))
    wide = final_offset(dataclasses.replace(PARAMS, drift_down_final_ground_speed_ratio=1.0),
                        100.0, wind_ne=(0.0, 5.6))
    assert narrow == pytest.approx(PARAMS.drift_down_final_cone_rad, abs=0.01)
    assert narrow + 0.2 < wide <= math.acos(5.6 / (2 * AIRSPEED)) + 0.01


EARLY = dataclasses.replace(PARAMS, drift_down_final_early_s=25.0,
                            drift_down_final_early_miss_m=5.0)


def drift_down_at(params, north_m, height_m, state=None, t0=0.0, wind_ne=(0.0, 7.0),
                  east_m=17.6):
    """The guidance state after four steps at (north_m, east_m) from the target, height_m
    up (by default 17.6 m downwind: 20 s into the wind at 0.8 m/s from the flare's aim,
    1.6 m downwind)."""
    if state is None:
        state = dataclasses.replace(guidance_init(MISSION, params, 0.0), started=True,
                                    sink_var_m2ps2=1.4 ** 2)
    for k in range(4):
        t = t0 + 0.25 * (k + 1)
        state, _, _ = guidance_step(state, nav(t, north_m, east_m, height_m, UPWIND, wind_ne),
                                    wind_estimate(t, wind_ne), MISSION, params, t)
    assert state.drift_down
    return state


def test_the_final_may_begin_early_where_it_already_predicts_a_landing_near_the_target():
    """101 m up (20 s to go above the 9-m flare at 4.6 m/s) in 7 m/s, where 20 s into the
    wind end on the target: with the early window it flies its final from here; 150 m
    across the wind it cannot land there and holds; 30 s out is beyond the window;
    without the window it holds until 15 s are left."""
    assert drift_down_at(PARAMS, 0.0, 101.0).phase == 'energy_management'
    early = drift_down_at(EARLY, 0.0, 101.0)
    assert early.phase == 'final_approach', early.status
    assert drift_down_at(EARLY, 150.0, 101.0).phase == 'energy_management'
    assert drift_down_at(EARLY, 0.0, 9.0 + 30.0 * 4.6).phase == 'energy_management'
    # begun, it goes on within the window though the landing it predicts moves away
    on = drift_down_at(EARLY, 150.0, 97.0, state=early, t0=1.0)
    assert on.phase == 'final_approach' and 'final into the wind' in on.status, on.status


# --- on the mission's wind forecast ---------------------------------------------------------

def forecast_mission(heights, from_deg, speeds, base=MISSION):
    return dataclasses.replace(base, wind_forecast_height_m=tuple(heights),
                               wind_forecast_from_deg=tuple(from_deg),
                               wind_forecast_speed_mps=tuple(speeds))


def final_heading_offset(mission, params=PARAMS, north_m=40.0, height_m=50.0):
    """The drift-down final's heading offset from into the wind [rad], 50 m up (9 s to
    go) and ``north_m`` north of the target, abeam it, in a measured 7 m/s westerly."""
    state = dataclasses.replace(guidance_init(mission, params, 0.0), started=True,
                                sink_var_m2ps2=1.4 ** 2)
    for k in range(4):
        t = 0.25 * (k + 1)
        state, cmd, _ = guidance_step(state, nav(t, north_m, 0.0, height_m, UPWIND, (0.0, 7.0)),
                                      wind_estimate(t, (0.0, 7.0)), mission, params, t)
    assert state.drift_down and 'final into the wind' in state.status, state.status
    return abs(wrap(cmd.heading_demand_rad - UPWIND))


def test_a_forecast_of_the_measured_wind_changes_nothing():
    same = forecast_mission((0.0, 1000.0), (270.0, 270.0), (7.0, 7.0))
    assert final_heading_offset(same) == pytest.approx(final_heading_offset(MISSION), abs=1e-9)


def test_told_the_wind_weakens_below_the_final_turns_further_off_it():
    """Into a weaker wind below, the canopy would go on upwind of its aim: the final
    turns further across to lose that ground; with the forecast off it flies as told
    nothing."""
    weak_below = forecast_mission((0.0, 10.0, 50.0, 1000.0), (270.0,) * 4,
                                  (1.0, 3.0, 7.0, 7.0))
    plain = final_heading_offset(MISSION)
    told = final_heading_offset(weak_below)
    assert told > plain + 0.1, (told, plain)
    ignored = final_heading_offset(
        weak_below, dataclasses.replace(PARAMS, drift_down_use_forecast=False))
    assert ignored == pytest.approx(plain, abs=1e-9)


def test_drift_down_parameters_are_validated():
    for name, bad in [('drift_down_wind_ratio', -0.1), ('drift_down_final_s', -1.0),
                      ('drift_down_final_cone_rad', 0.0), ('drift_down_final_cone_rad', 4.0),
                      ('drift_down_gust_time_s', 0.0), ('drift_down_sink_time_s', 0.0),
                      ('drift_down_converge_s', 0.0), ('drift_down_upwind_margin_mps', -0.1),
                      ('drift_down_half_width_turn_radii', 0.0),
                      ('drift_down_max_offset_rad', 0.0), ('drift_down_max_offset_rad', 3.5),
                      ('drift_down_final_ground_speed_ratio', -0.1),
                      ('drift_down_final_bias_m', -1.0), ('drift_down_final_early_s', -1.0),
                      ('drift_down_final_early_miss_m', -0.1)]:
        with pytest.raises(ParameterError, match=name):
            validate(dataclasses.replace(PARAMS, **{name: bad}))


def fly_downwind_of_the_target(params, sink_var, steps=8):
    """300 m downwind of the target, 1000 m up, heading downwind in 7 m/s."""
    state = dataclasses.replace(guidance_init(MISSION, params, 0.0), started=True,
                                sink_var_m2ps2=sink_var)
    for k in range(steps):
        t = 0.25 * (k + 1)
        state, cmd, _ = guidance_step(state, nav(t, 0.0, 300.0, 1000.0, math.pi / 2, (0.0, 7.0)),
                                      wind_estimate(t, (0.0, 7.0)), MISSION, params, t)
    return state, cmd


def test_the_drift_down_alone_turns_on_the_reserve_beyond_the_plans_rate():
    """Downwind of the target and heading away from it, the hold turns back into the
    wind: its heading loop asks 0.3/s of a half turn, beyond the plans' 0.28 rad/s.  Given
    a reserve (the full stroke's rate) it asks up to that; without one, or flying the
    pattern in smooth air, it stays within the plans' rate."""
    reserve = dataclasses.replace(PARAMS, drift_down_turn_rate_limit_radps=0.45)
    state, cmd = fly_downwind_of_the_target(reserve, 1.4 ** 2)
    assert state.drift_down and abs(cmd.turn_rate_demand_radps) == pytest.approx(0.45)
    state, cmd = fly_downwind_of_the_target(PARAMS, 1.4 ** 2)
    assert state.drift_down and abs(cmd.turn_rate_demand_radps) == pytest.approx(0.28)
    for sink_var in (0.0, 0.1 ** 2):
        state, cmd = fly_downwind_of_the_target(reserve, sink_var)
        assert not state.drift_down and abs(cmd.turn_rate_demand_radps) <= 0.28 + 1e-12


def holding_error_m(params, sink_var, east_m=-400.0, height_m=200.0):
    """The hold's distance [m] to its station, from its status, 400 m upwind of the
    target on the wind line in 7 m/s (both stations, scaled or not, downwind of it)."""
    state = drift_down_at(params, 0.0, height_m, east_m=east_m,
                          state=dataclasses.replace(guidance_init(MISSION, params, 0.0),
                                                    started=True, sink_var_m2ps2=sink_var))
    m = re.search(r'holding station (\d+) m off', state.status)
    assert m, state.status
    return float(m.group(1))


def test_in_lighter_air_the_upwind_margins_shrink_with_the_measured_sigma():
    """Sized for a measured sigma of 0.9 m/s, the margins (1 m/s a second of hold left,
    and the 20-m bias) keep half their length at 0.45 m/s: the station comes that much
    nearer the target, i.e. farther downwind of a canopy upwind of it; at or above
    0.9 m/s, and with the scaling off, the station is where it was."""
    params = dataclasses.replace(PARAMS, drift_down_final_bias_m=20.0)
    scaled = dataclasses.replace(params, drift_down_margin_ref_sigma_mps=0.9)
    # 200 m up, 4.6 m/s above the 9-m flare: 41.5 s to go, 26.5 s of hold left
    margin = 1.0 * ((200.0 - 9.0) / 4.6 - 15.0) + 20.0
    plain = holding_error_m(params, 0.45 ** 2)
    assert holding_error_m(scaled, 0.45 ** 2) == pytest.approx(plain + 0.5 * margin, abs=1.5)
    for sigma in (0.9, 1.4):
        assert holding_error_m(scaled, sigma ** 2) == pytest.approx(
            holding_error_m(params, sigma ** 2), abs=0.5)
