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


def fly_hold(start_ne, wind_ne, seconds, psi=0.0, dt=0.1):
    """Ground-frame closed loop; returns the distances from the station over time."""
    pos = np.array(start_ne, dtype=float)
    side = 1
    station = (0.0, 0.0)
    dist = []
    for _ in range(int(seconds / dt)):
        d = dd.hold_demand(pos, station, wind_ne, AIRSPEED, UPWIND, side, 8.0, 35.0)
        side = d.side
        err = wrap(d.heading_rad - psi)
        psi += max(-TURN_RATE * dt, min(TURN_RATE * dt, 1.5 * err * dt))
        pos += dt * (AIRSPEED * np.array([math.cos(psi), math.sin(psi)]) + wind_ne)
        dist.append(math.hypot(*pos))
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
    ((0.0, 7.0), 0.1, False),     # smooth air: the pattern
    ((0.0, 4.0), 1.4, False),     # 0.5 of the airspeed: the pattern
])
def test_it_engages_in_gusty_air_on_a_wind_near_the_airspeed(wind_ne, sigma, engaged):
    state, cmd, changes = fly(PARAMS, wind_ne, sigma ** 2)
    assert state.drift_down is engaged
    if engaged:
        assert state.phase == 'final_approach'
        assert any('drift-down' in c.reason for c in changes)
        assert 'drift-down' in state.status
        assert cmd.heading_demand_rad is not None and cmd.brake_sym == 0.0
    off, _, _ = fly(dataclasses.replace(PARAMS, drift_down_wind_ratio=0.0), wind_ne, sigma ** 2)
    assert off.drift_down is False


def test_drift_down_parameters_are_validated():
    for name, bad in [('drift_down_wind_ratio', -0.1), ('drift_down_final_s', -1.0),
                      ('drift_down_final_cone_rad', 0.0), ('drift_down_final_cone_rad', 4.0),
                      ('drift_down_gust_time_s', 0.0), ('drift_down_sink_time_s', 0.0),
                      ('drift_down_converge_s', 0.0), ('drift_down_upwind_margin_mps', -0.1),
                      ('drift_down_half_width_turn_radii', 0.0)]:
        with pytest.raises(ParameterError, match=name):
            validate(dataclasses.replace(PARAMS, **{name: bad}))
