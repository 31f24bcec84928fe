"""The guidance step on hand-made inputs: phase events, landing decision, invalid input,
limits, no NaN."""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from airdrop_gnc.guidance import (PHASES, GuidanceParams, Mission, guidance_init,
                                  guidance_step)
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate

PARAMS = GuidanceParams()          # GPDAS-class defaults
MISSION = Mission(loiter_radius_m=200.0)


def nav(t, n, e, h, psi, v=(0.0, -15.7, 3.74), valid=True, r=0.0):
    return NavEstimate(t_s=t, position_ned_m=np.array([n, e, -h], dtype=float),
                       velocity_ned_mps=np.array(v, dtype=float),
                       quat_frd_to_ned=np.array([1.0, 0.0, 0.0, 0.0]),
                       rates_frd_radps=np.array([0.0, 0.0, r]), heading_rad=psi,
                       covariance=np.eye(9), valid=valid)


def wind(t, wn=0.0, we=0.0, converged=True):
    return WindEstimate(t_s=t, wind_ned_mps=np.array([wn, we, 0.0]), airspeed_mps=15.7,
                        covariance=np.eye(3), converged=converged)


def run(steps, mission=MISSION, params=PARAMS, state=None):
    state = state or guidance_init(mission, params, steps[0][0].t_s)
    out = []
    for nv, wd in steps:
        state, cmd, changes = guidance_step(state, nv, wd, mission, params, nv.t_s)
        out.append((state, cmd, changes))
    return state, out


def test_first_step_reports_homing_and_homes_toward_the_loiter_point():
    _, out = run([(nav(0.0, 0.0, 3000.0, 1500.0, 0.0), wind(0.0))])
    state, cmd, changes = out[0]
    assert [c.phase for c in changes] == ['homing'] and changes[0].t_s == 0.0
    assert cmd.phase == 'homing' and cmd.heading_demand_rad == pytest.approx(-math.pi / 2)
    assert cmd.turn_rate_demand_radps == -PARAMS.turn_rate_limit_radps   # turn left, clamped
    assert not cmd.release_cluster


def test_homing_corrects_for_the_wind():
    """Target due west, wind blowing north at 5 m/s: crab to the left of west."""
    _, out = run([(nav(0.0, 0.0, 3000.0, 1500.0, -math.pi / 2), wind(0.0, wn=5.0))])
    psi_d = out[0][1].heading_demand_rad
    assert psi_d == pytest.approx(-math.pi / 2 - math.asin(5.0 / 15.7))


def test_invalid_nav_holds_the_last_brake_wings_level():
    m = Mission(loiter_radius_m=200.0, final_approach_length_m=300.0)
    # straight-in on the final line with excess: some brake is commanded
    steps = [(nav(t, -1500.0 + 10.7 * t, 0.0, 600.0 - 3.8 * t, 0.0, v=(10.7, 0, 3.8)),
              wind(t, wn=-5.0)) for t in np.arange(0.0, 5.0, 0.25)]
    state, out = run(steps, mission=m)
    last = out[-1][1]
    assert last.phase == 'final_approach' and last.brake_sym > 0.0
    bad = [nav(5.0, -1446.5, 0.0, 581.0, 0.0, valid=False),
           nav(5.25, float("nan"), 0.0, 580.0, 0.0),
           nav(5.5, -1440.0, 0.0, 580.0, float("inf"))]
    for nv in bad:
        state, cmd, changes = guidance_step(state, nv, wind(nv.t_s, wn=-5.0), m, PARAMS, nv.t_s)
        assert changes == ()
        assert cmd.turn_rate_demand_radps == 0.0 and cmd.brake_sym == last.brake_sym
        assert cmd.phase == 'final_approach' and 'nav invalid' in state.status
    state, cmd, _ = guidance_step(state, nav(5.75, -1440.0, 0.0, 579.0, 0.0, v=(10.7, 0, 3.8)),
                                  wind(5.75, wn=-5.0), m, PARAMS, 5.75)
    assert 'nav invalid' not in state.status


def test_flare_is_the_landing_decision_and_ramps_the_brake():
    m = Mission(final_approach_length_m=300.0, flare_height_m=8.0)
    t, steps = 0.0, []
    for h in (20.0, 12.0, 8.5, 7.9, 7.0, 6.0, 5.0, 4.0, 0.4):
        steps.append((nav(t, -30.0 + t, 0.0, h, 0.0, v=(10.7, 0, 3.8)), wind(t, wn=-5.0)))
        t += 0.25
    state, out = run(steps, mission=m)
    phases = [c.phase for _, _, ch in out for c in ch]
    assert phases[-2:] == ['flare', 'landed']
    i_flare = next(i for i, (_, cmd, _) in enumerate(out) if cmd.phase == 'flare')
    assert steps[i_flare][0].position_ned_m[2] >= -8.0                  # at flare height
    assert all(cmd.release_cluster for _, cmd, _ in out[i_flare:])
    assert not any(cmd.release_cluster for _, cmd, _ in out[:i_flare])
    flare_cmds = [cmd for _, cmd, _ in out[i_flare:-1]]
    assert all(c.turn_rate_demand_radps == 0.0 for c in flare_cmds)      # wings level
    assert flare_cmds[2].brake_sym == pytest.approx(1.0)                  # full after 0.5 s
    assert flare_cmds[0].brake_sym < flare_cmds[1].brake_sym < 1.0
    assert flare_cmds[0].heading_demand_rad == pytest.approx(0.0, abs=0.4)  # into the wind
    landed = out[-1][1]
    assert landed.phase == 'landed' and landed.brake_sym == 0.0
    assert landed.turn_rate_demand_radps == 0.0 and landed.release_cluster


def test_landed_when_vertical_speed_stays_near_zero():
    """A height estimate 3 m off on the ground: landed from the vertical speed."""
    m = Mission(flare_height_m=8.0)
    steps = [(nav(0.0, 0.0, 0.0, 7.0, 0.0, v=(5.0, 0.0, 4.0)), wind(0.0))]
    steps += [(nav(0.25 * k, 0.0, 0.0, 3.0, 0.0, v=(0.0, 0.0, 0.05)), wind(0.25 * k))
              for k in range(1, 8)]
    _, out = run(steps, mission=m)
    phases = [c.phase for _, _, ch in out for c in ch]
    assert phases == ['homing', 'flare', 'landed']
    t_landed = next(c.t_s for _, _, ch in out for c in ch if c.phase == 'landed')
    assert t_landed == pytest.approx(0.25 + PARAMS.landed_confirm_s)


def test_a_new_mission_restarts_homing():
    m2 = dataclasses.replace(MISSION, target_ne_m=(500.0, 800.0), loiter_ne_m=(500.0, 800.0))
    state, _ = run([(nav(0.0, 0.0, 3000.0, 1500.0, 0.0), wind(0.0))])
    state, cmd, changes = guidance_step(state, nav(0.25, 0.0, 2996.0, 1499.0, -1.5), wind(0.25),
                                        m2, PARAMS, 0.25)
    assert [c.phase for c in changes] == ['homing'] and 'new mission' in changes[0].reason
    bearing = math.atan2(800.0 - 2996.0, 500.0)
    assert cmd.heading_demand_rad == pytest.approx(bearing)
    # a change of a field that does not move the approach is taken without a new phase
    m3 = dataclasses.replace(m2, navigation_mode='gnss_only')
    _, _, changes = guidance_step(state, nav(0.5, 0.0, 2992.0, 1498.0, -1.5), wind(0.5),
                                  m3, PARAMS, 0.5)
    assert changes == ()


def test_no_nan_and_limits_on_random_inputs():
    """Random poses, winds up to above the airspeed, unconverged or NaN wind estimates."""
    rng = np.random.default_rng(7)
    state = guidance_init(MISSION, PARAMS, 0.0)
    for k in range(600):
        t = 0.25 * k
        n, e = rng.uniform(-4000, 4000, 2)
        h = rng.choice([rng.uniform(0, 40), rng.uniform(0, 2000)])
        v = (*rng.uniform(-25, 25, 2), rng.uniform(-1, 8))
        wn, we = rng.uniform(-20, 20, 2)
        wd = wind(t, wn, we, converged=bool(rng.integers(2)))
        if k % 37 == 0:
            wd = dataclasses.replace(wd, wind_ned_mps=np.array([np.nan, 0.0, 0.0]))
        if k % 50 == 0:
            state = guidance_init(MISSION, PARAMS, t)      # restart from homing now and then
        state, cmd, changes = guidance_step(state, nav(t, n, e, h, rng.uniform(-4, 4), v=v,
                                                       r=rng.uniform(-0.2, 0.2)),
                                            wd if k % 11 else None, MISSION, PARAMS, t)
        assert math.isfinite(cmd.turn_rate_demand_radps) and math.isfinite(cmd.brake_sym)
        assert abs(cmd.turn_rate_demand_radps) <= PARAMS.turn_rate_limit_radps
        cap = 1.0 if cmd.phase in ('flare', 'landed') else PARAMS.brake_sym_max
        assert 0.0 <= cmd.brake_sym <= cap
        assert cmd.heading_demand_rad is None or math.isfinite(cmd.heading_demand_rad)
        assert cmd.phase in PHASES and all(c.phase in PHASES for c in changes)


def test_the_last_s_turn_leg_heads_back_to_the_line():
    """S-turns done (nothing left to burn) 60 m right of the final line, on the leg back
    (turning left): the heading demand points back to the line at least as steeply as the
    cross-track law would, not parallel to the line (the energy angle is ~0 there)."""
    along, cross = 1000.0, 60.0
    height = MISSION.flare_height_m + along / 4.3           # a little low: no S-turn
    state = dataclasses.replace(guidance_init(MISSION, PARAMS, 0.0), started=True,
                                phase='final_approach', on_final_line=True,
                                final_line_heading_rad=0.0, approach_heading_rad=0.0,
                                s_turn_sign=-1)
    state, cmd, _ = guidance_step(state, nav(0.0, -along, cross, height, 0.0,
                                             v=(15.7, 0.0, 3.74)),
                                  wind(0.0), MISSION, PARAMS, 0.0)
    assert 'last S-turn leg' in state.status, state.status
    lookahead = PARAMS.line_lookahead_turn_radii * PARAMS.turn_radius_m
    assert cmd.heading_demand_rad <= -math.atan(cross / lookahead) + 1e-6
