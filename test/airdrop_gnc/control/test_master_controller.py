"""Master controller: 4 Hz output, arbitration of ground commands, holds, phase log."""
import math

import numpy as np
import pytest

from airdrop_gnc.control.allocation import LinePullCommand, pull_fractions
from airdrop_gnc.control.ground_command import GroundCommand
from airdrop_gnc.control.master_controller import (MasterParams, check_mission, master_init,
                                                   master_step)
from airdrop_gnc.control.turn_controller import TurnControllerParams
from airdrop_gnc.guidance.command import GuidanceCommand
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.navigation.estimate import NavEstimate
from airdrop_sim.params_io import ParameterError

# The unit plant has no payload twist, so the yaw-rate low-pass is off here; the filter
# has its own test below.
PARAMS = MasterParams(turn=TurnControllerParams(measurement_filter_s=0.0))
STROKE = PARAMS.allocation.full_stroke_m


def nav(t, yaw_rate=0.0, valid=True):
    return NavEstimate(t_s=t, position_ned_m=np.array([0.0, 0.0, -800.0]),
                       velocity_ned_mps=np.array([14.5, 0.0, 5.6]),
                       quat_frd_to_ned=np.array([1.0, 0.0, 0.0, 0.0]),
                       rates_frd_radps=np.array([0.0, 0.0, yaw_rate]), heading_rad=0.0,
                       covariance=np.eye(9), valid=valid)


def steady(rate=0.0, brake=0.2, phase='homing'):
    return lambda t: GuidanceCommand(t, phase, rate, brake)


def run(guidance, duration_s=10.0, dt=0.01, ground=None, mission=None, params=PARAMS,
        plant_k=0.12, plant_tau_s=1.0):
    """Drive the master at call step dt with a first-order yaw plant on the line pulls.

    ``ground`` maps a call index to the ground commands received at that call.
    Returns the list of (t, output, plant yaw rate) and the final state.
    """
    state = master_init(mission or Mission(), params, 0.0)
    decay = math.exp(-dt / plant_tau_s)
    yaw_rate, delta_a = 0.0, 0.0
    rows = []
    for k in range(int(round(duration_s / dt))):
        t = k * dt
        cmds = tuple((ground or {}).get(k, ()))
        state, out = master_step(state, t, guidance(t), nav(t, yaw_rate), cmds, params, dt)
        if out.line_pull is not None:
            delta_a = pull_fractions(out.line_pull, params.allocation)[1]
        rows.append((t, out, yaw_rate))
        yaw_rate = decay * yaw_rate + (1 - decay) * plant_k * delta_a
    return rows, state


def ticks(rows):
    return [(t, out) for t, out, _ in rows if out.line_pull is not None]


def all_events(rows):
    return [e for _, out, _ in rows for e in out.events]


# ---- 4 Hz -------------------------------------------------------------------------

def test_outputs_exactly_at_4_hz_over_10_s_at_a_0p01_s_call_step():
    rows, state = run(steady(0.05))
    out_times = np.array([t for t, _ in ticks(rows)])
    assert len(rows) == 1000 and len(out_times) == 40
    np.testing.assert_allclose(out_times, 0.25 * np.arange(40), atol=1e-9)
    assert state.counters.outputs == 40
    assert all(out.line_pull is None for _, out, _ in rows
               if not np.isclose(out.t_s / 0.25, round(out.t_s / 0.25), atol=1e-6))


def test_a_call_step_that_does_not_divide_the_period_still_gives_40_outputs():
    rows, _ = run(steady(0.05), dt=0.03, duration_s=10.02)      # calls 0 ... 9.99 s
    out_times = np.array([t for t, _ in ticks(rows)])
    assert len(out_times) == 40
    lag = out_times - 0.25 * np.arange(40)                       # first call on or after
    assert np.all(lag >= -1e-9) and np.all(lag < 0.03)


def test_a_slow_caller_gets_one_output_per_call_not_a_burst():
    rows, _ = run(steady(0.05), dt=0.6, duration_s=6.0)
    assert len(ticks(rows)) == 10 == len(rows)
    # A 2 s gap, then 0.01 s calls: missed ticks are skipped, the 4 Hz grid resumes.
    state = master_init(Mission(), PARAMS, 0.0)
    times = [0.0, 2.0] + [2.0 + 0.01 * k for k in range(1, 100)]
    out_times, prev = [], None
    for t in times:
        dt = 0.01 if prev is None else t - prev
        state, out = master_step(state, t, steady()(t), nav(t), (), PARAMS, dt)
        prev = t
        if out.line_pull is not None:
            out_times.append(t)
    np.testing.assert_allclose(out_times, [0.0, 2.0, 2.25, 2.5, 2.75], atol=1e-9)


# ---- ground commands -----------------------------------------------------------------

def test_valid_new_target_replaces_the_mission_target_and_is_reported():
    cmd = GroundCommand('new_target', 1.0, 7, target_ne_m=(120.0, -40.0))
    rows, state = run(steady(), duration_s=3.0, ground={101: [cmd]})     # t = 1.01 s
    t, out, _ = rows[101]
    assert ('ground command 7: new target (120, -40) accepted, loiter point moved with it'
            in out.events)
    assert out.line_pull is None                               # reported between ticks too
    assert state.mission.target_ne_m == (120.0, -40.0)
    assert state.mission.loiter_ne_m == (120.0, -40.0)        # it was the target
    assert rows[100][1].mission.target_ne_m == (0.0, 0.0)       # before: the injected one
    assert rows[-1][1].mission == state.mission
    assert state.last_seq == 7 and state.counters.ground_accepted == 1
    # A separate loiter point stays where it is.
    mission = Mission(loiter_ne_m=(500.0, 500.0))
    _, state = run(steady(), duration_s=2.0, ground={100: [cmd]}, mission=mission)
    assert state.mission.target_ne_m == (120.0, -40.0)
    assert state.mission.loiter_ne_m == (500.0, 500.0)


def test_stale_and_malformed_commands_are_refused_and_guidance_keeps_flying():
    baseline, _ = run(steady(0.06))
    stale = GroundCommand('new_target', 2.0 - 3.1, 7, target_ne_m=(120.0, -40.0))
    bad = GroundCommand('new_target', 3.0, 8, target_ne_m=(math.nan, 10.0))
    far = GroundCommand('new_target', 4.0, 9, target_ne_m=(30000.0, 0.0))
    fast = GroundCommand('manual_turn', 5.0, 10, turn_rate_radps=0.5, duration_s=5.0)
    rows, state = run(steady(0.06), ground={200: [stale], 300: [bad], 400: [far],
                                            500: [fast]})
    events = all_events(rows)
    assert ('ground command 7 refused: stale: sent_s -1.10 s, age 3.10 s > max_age_s '
            '2.00 s') in events
    assert 'ground command 8 refused: not finite: target_ne_m is (nan, 10)' in events
    assert any(e.startswith('ground command 9 refused: target too far') for e in events)
    assert any(e.startswith('ground command 10 refused: turn too fast') for e in events)
    assert state.counters.ground_refused == 4 and state.last_seq is None
    assert [r.seq for r in state.refused] == [7, 8, 9, 10]
    assert state.refused[0].t_s == pytest.approx(2.0) and state.refused[0].kind == 'new_target'
    assert state.mission == Mission()
    for (t0, a, _), (t1, b, _) in zip(baseline, rows):
        assert a.line_pull == b.line_pull and b.source == 'guidance'


def test_manual_turn_overrides_for_its_duration_then_reverts():
    cmd = GroundCommand('manual_turn', 2.0, 3, turn_rate_radps=0.1, duration_s=3.0)
    rows, state = run(steady(0.0, brake=0.2), ground={200: [cmd]})
    events = all_events(rows)
    assert ('ground command 3: manual turn +0.100 rad/s for 3 s accepted (until t=5.00 s)'
            in events)
    assert 'manual turn (ground command 3) ended at t=5.00 s: back to guidance' in events
    for t, out in ticks(rows):
        if 2.0 <= t < 5.0 - 1e-9:
            assert out.source == 'ground' and out.turn_rate_demand_radps == 0.1
            assert out.brake_sym == 0.2                      # the guidance brake is kept
        else:
            assert out.source == 'guidance' and out.turn_rate_demand_radps == 0.0
    by_t = {round(t, 2): (out, r) for t, out, r in rows}
    out_45, rate_45 = by_t[4.75]
    assert out_45.line_pull.right_m - out_45.line_pull.left_m > 0.5   # right brake
    assert rate_45 > 0.06                                    # the plant is turning right
    assert abs(by_t[9.75][1]) < 0.02                         # and levels out again after


def test_abort_is_wings_level_full_brake_and_release_until_resume_auto():
    rows, state = run(steady(0.08, brake=0.1), duration_s=12.0,
                      ground={200: [GroundCommand('abort', 2.0, 1)],
                              1000: [GroundCommand('resume_auto', 10.0, 2)]})
    events = all_events(rows)
    assert ('ground command 1: abort accepted: wings level, brake_sym 1, '
            'cluster release requested') in events
    assert 'ground command 2: resume_auto accepted: back to guidance' in events
    tick = dict((round(t, 2), out) for t, out in ticks(rows))
    assert tick[1.75].source == 'guidance' and not tick[1.75].release_cluster
    assert tick[2.0].source == 'ground' and tick[2.0].release_cluster
    assert tick[2.0].turn_rate_demand_radps == 0.0 and tick[2.0].brake_sym == 1.0
    flare = tick[9.75].line_pull                                 # full flare, no turn left
    assert (flare.left_m, flare.right_m) == (STROKE, STROKE)
    assert tick[10.0].source == 'guidance'
    assert tick[11.75].release_cluster                        # a release is not undone


def test_nan_guidance_holds_the_previous_output_and_is_reported():
    def guidance(t):
        rate = math.nan if 3.0 <= t < 3.6 else 0.05
        return GuidanceCommand(t, 'homing', rate, 0.2)
    rows, state = run(guidance, duration_s=5.0)
    tick = dict((round(t, 2), out) for t, out in ticks(rows))
    before = tick[2.75].line_pull
    for t in (3.0, 3.25, 3.5):
        assert tick[t].line_pull == before and tick[t].held
        assert any('guidance turn_rate_demand_radps is nan: holding previous output' in e
                   for e in tick[t].events)
    assert not tick[3.75].held and tick[3.75].line_pull != before
    assert state.counters.held_outputs == 3 and state.counters.outputs == 20


@pytest.mark.parametrize('field, value', [('brake_sym', math.inf),
                                          ('heading_demand_rad', math.nan),
                                          ('phase', 'cruise'), ('t_s', math.nan)])
def test_any_bad_guidance_field_holds_the_output(field, value):
    def guidance(t):
        cmd = dict(t_s=t, phase='homing', turn_rate_demand_radps=0.05, brake_sym=0.2)
        if 1.0 <= t < 1.2:
            cmd[field] = value
        return GuidanceCommand(**cmd)
    rows, _ = run(guidance, duration_s=2.0)
    tick = dict((round(t, 2), out) for t, out in ticks(rows))
    assert tick[1.0].held and tick[1.0].line_pull == tick[0.75].line_pull
    assert any(field in e and 'holding previous output' in e for e in tick[1.0].events)


def test_missing_guidance_before_the_first_command_holds_neutral():
    state = master_init(Mission(), PARAMS, 0.0)
    state, out = master_step(state, 0.0, None, nav(0.0), (), PARAMS, 0.01)
    assert out.held and out.line_pull == LinePullCommand(0.0, 0.0, False)
    assert 'no guidance command: holding previous output' in out.events[0]


def test_the_phase_log_records_guidance_phase_changes_with_their_times():
    def guidance(t):
        phase = ('homing' if t < 3.015 else 'energy_management' if t < 6.5
                 else 'final_approach' if t < 8.0 else 'flare')
        return GuidanceCommand(t, phase, 0.0, 1.0 if phase == 'flare' else 0.0)
    rows, state = run(guidance)
    log = [(round(c.t_s, 6), c.phase) for c in state.phase_log]
    assert log == [(0.0, 'homing'), (3.02, 'energy_management'), (6.5, 'final_approach'),
                   (8.0, 'flare')]
    assert 'phase homing -> energy_management at t=3.02 s' in all_events(rows)
    assert state.phase_log[1].reason == 'guidance: homing -> energy_management'
    assert rows[-1][1].phase == 'flare'


def test_a_guidance_cluster_release_is_reported_and_latched():
    def guidance(t):
        return GuidanceCommand(t, 'final_approach', 0.0, 0.3, release_cluster=2.0 <= t < 3.0)
    rows, _ = run(guidance, duration_s=5.0)
    events = all_events(rows)
    assert events.count('cluster release requested by guidance at t=2.00 s') == 1
    assert 'phase final_approach at t=0.00 s (first)' in events
    assert not rows[199][1].release_cluster
    assert all(out.release_cluster for t, out, _ in rows if t >= 2.0)


def test_limits_are_enforced_on_the_guidance_demand():
    rows, _ = run(steady(0.5, brake=-0.3), duration_s=3.0)
    outs = [out for _, out in ticks(rows)]
    assert all(out.turn_rate_demand_radps == 0.14 and out.brake_sym == 0.0 for out in outs)
    reports = [e for e in all_events(rows) if 'out of limits' in e]
    assert reports == ['guidance demand out of limits: turn_rate_demand_radps +0.500 '
                       'clipped to +-0.140; brake_sym -0.3 clipped to [0, 1]']
    assert all(0.0 <= out.line_pull.left_m <= STROKE and 0.0 <= out.line_pull.right_m <= STROKE
               for out in outs)


def test_lost_navigation_runs_feed_forward_and_is_reported_once():
    state = master_init(Mission(), PARAMS, 0.0)
    events = []
    for k in range(100):
        t = k * 0.01
        state, out = master_step(state, t, GuidanceCommand(t, 'homing', 0.06, 0.3),
                                 nav(t, valid=False), (), PARAMS, 0.01)
        events += out.events
    assert events.count('navigation yaw rate unavailable: turn control feed-forward only') == 1
    assert out.line_pull is None and state.turn.delta_a == pytest.approx(0.06 / 0.12)


def test_closed_loop_turn_reaches_the_demanded_rate():
    rows, _ = run(steady(0.1, brake=0.0), duration_s=20.0)
    late = np.array([r for t, _, r in rows if t >= 8.0])
    assert np.all(np.abs(late - 0.1) < 0.005)


def test_the_clock_must_run_forward():
    state = master_init(Mission(), PARAMS, 0.0)
    state, _ = master_step(state, 1.0, steady()(1.0), nav(1.0), (), PARAMS, 0.01)
    with pytest.raises(ValueError, match='overlaps'):
        master_step(state, 1.0, steady()(1.0), nav(1.0), (), PARAMS, 0.01)
    with pytest.raises(ValueError, match='overlaps'):
        master_step(state, 1.01, steady()(1.01), nav(1.01), (), PARAMS, 0.5)
    with pytest.raises(ValueError, match='dt'):
        master_step(state, 1.01, steady()(1.01), nav(1.01), (), PARAMS, 0.0)


# ---- mission injection ---------------------------------------------------------------

def test_mission_is_validated_at_injection():
    mission = check_mission({'target_ne_m': [100.0, 50.0], 'loiter_radius_m': 200.0}, PARAMS)
    assert mission.target_ne_m == (100.0, 50.0) and mission.loiter_ne_m == (0.0, 0.0)
    assert PARAMS.min_loiter_radius_m == pytest.approx(14.5 / (0.8 * 0.14))
    cases = [({'loiter_radius_m': 100.0}, 'loiter_radius_m', 'tighter than 129.5 m'),
             ({'hover_radius_m': 150.0}, 'hover_radius_m', 'unknown key'),
             ({'expected_glide_ratio': math.nan}, 'expected_glide_ratio', 'finite'),
             ({'target_ne_m': [25000.0, 0.0]}, 'target_ne_m', 'beyond mission_radius_m'),
             ({'loiter_ne_m': [0.0, -21000.0]}, 'loiter_ne_m', 'beyond mission_radius_m'),
             ({'control_mode': 'manual'}, 'control_mode', 'must be one of')]
    for data, name, text in cases:
        with pytest.raises(ParameterError, match=name) as err:
            master_init(data, PARAMS, 0.0)
        assert text in str(err.value)
    with pytest.raises(ParameterError, match='loiter_radius_m'):
        master_init(Mission(loiter_radius_m=50.0), PARAMS, 0.0)


def test_master_params_are_validated():
    with pytest.raises(ParameterError, match='control_rate_hz'):
        MasterParams(control_rate_hz=0.0)
    with pytest.raises(ParameterError, match='abort_brake_sym'):
        MasterParams(abort_brake_sym=1.2)


def test_yaw_rate_low_pass_rejects_a_riser_twist_oscillation():
    """A 2 s yaw oscillation of the payload (riser twist) on top of a steady 0.05 rad/s
    turn: with the 1 s low-pass the asymmetric brake swings far less than without."""
    from airdrop_gnc.control.master_controller import _filtered_yaw_rate
    swings = {}
    for tau in (0.0, 1.0):
        f, values = None, []
        for k in range(2000):
            t = k * 0.01
            measured = 0.05 + 0.05 * math.sin(2 * math.pi * t / 2.0)
            f = _filtered_yaw_rate(f, measured, 0.01, tau)
            if t > 10.0:
                values.append(f)
        swings[tau] = max(values) - min(values)
    assert swings[0.0] == pytest.approx(0.1, rel=0.01)
    assert swings[1.0] < 0.35 * swings[0.0]
