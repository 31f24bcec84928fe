"""One steering winch: motor curve, lag, rate limit, load, stops, backlash, potentiometer."""
import math

import numpy as np
import pytest

from airdrop_sim.hardware.winch import (FAULT_TENSION_ABOVE_STALL, WinchParams, WinchState,
                                        read_potentiometer_m, winch_initial_state, winch_step)
from airdrop_sim.params_io import ParameterError, from_mapping

P = WinchParams()
QUIET = WinchParams(pot_noise_sigma_m=0.0)
DT = 0.005


def run_open_loop(state, command, tension, duration_s, params=QUIET, dt=DT, seed=0):
    """Constant command and tension; returns the final state and the outputs."""
    rng = np.random.default_rng(seed)
    outs = []
    for _ in range(round(duration_s / dt)):
        state, out = winch_step(state, command, tension, params, dt, rng)
        outs.append(out)
    return state, outs


def test_derived_figures_of_the_defaults():
    assert P.full_stroke_m == 1.30
    assert P.stall_line_tension_n == pytest.approx(1000.0)     # 0.8 N m * 50 / 0.04 m
    assert P.no_load_line_speed_mps == pytest.approx(0.5)      # 625 rad/s * 0.04 m / 50
    assert P.pot_lsb_m == pytest.approx(1.30 / 4095)


@pytest.mark.parametrize('command, tension, speed', [
    (0.5, 0.0, 0.25),      # 0.5 * (0.5 - 0)
    (0.5, 200.0, 0.15),    # 0.5 * (0.5 - 0.2)
    (1.0, 0.0, 0.40),      # 0.5 m/s no-load, held to the 0.4 m/s governor
    (1.0, 400.0, 0.30),    # 0.5 * (1 - 0.4)
    (-0.3, 0.0, -0.15),
    (-0.3, 400.0, -0.35),  # the load speeds paying out
])
def test_steady_line_speed_follows_the_torque_speed_curve(command, tension, speed):
    start = winch_initial_state(QUIET, 0.65)
    _, outs = run_open_loop(start, command, tension, 1.5)
    assert outs[-1].velocity_mps == pytest.approx(speed, abs=1e-4)
    assert outs[-1].motor_velocity_mps == pytest.approx(speed, abs=1e-4)


@pytest.mark.parametrize('dt', [0.001, 0.02, 0.1])
def test_motor_lag_is_first_order_with_the_configured_time_constant(dt):
    # u = 0.5, no load: target 0.25 m/s (below the governor); v(tau) = 0.25 (1 - 1/e)
    # whatever the step, because the lag is integrated exactly.
    state = winch_initial_state(QUIET, 0.2)
    state, _ = run_open_loop(state, 0.5, 0.0, P.motor_time_constant_s, dt=dt)
    assert state.motor_velocity_mps == pytest.approx(0.25 * (1.0 - math.exp(-1.0)), rel=1e-9)
    # position: x(t) = v (t - tau (1 - e^-t/tau)), exact too (the play is taken up)
    assert state.position_m - 0.2 == pytest.approx(0.25 * 0.1 * math.exp(-1.0), rel=1e-9)


def time_to_pull(tension, distance=0.5, command=1.0):
    state = winch_initial_state(QUIET, 0.0)
    rng = np.random.default_rng(0)
    for k in range(1, 100_000):
        state, out = winch_step(state, command, tension, QUIET, DT, rng)
        if out.position_m >= distance:
            return k * DT
    raise AssertionError('never got there')


def analytic_time_to_pull(distance, v_target, v_max=0.4, tau=0.1):
    """First-order lag from rest towards v_target, clamped at v_max."""
    if v_target <= v_max:
        # x = v (t - tau (1 - e^-t/tau)) ~ v (t - tau) once t >> tau
        return distance / v_target + tau
    t1 = tau * math.log(v_target / (v_target - v_max))    # reaches the governor
    x1 = v_target * (t1 - tau * (1.0 - math.exp(-t1 / tau)))
    return t1 + (distance - x1) / v_max


def test_heavy_line_load_slows_reeling_in():
    times = [time_to_pull(t) for t in (100.0, 400.0, 800.0)]
    assert times[0] < times[1] < times[2]
    # full drive: target 0.45 m/s (held to 0.4 by the governor), 0.3 m/s, 0.1 m/s
    for t, v in zip(times, (0.45, 0.3, 0.1)):
        expected = analytic_time_to_pull(0.5, v)
        assert expected - 1e-6 <= t <= expected + DT + 1e-6   # first step past 0.5 m
    assert times[0] == pytest.approx(1.32, abs=0.01)
    assert times[2] == pytest.approx(5.1, abs=0.01)


def test_past_stall_the_winch_is_back_driven_and_says_so():
    start = winch_initial_state(QUIET, 1.0)
    # 1200 N > 1000 N stall: full pull still pays out at 0.5 * (1 - 1.2) = -0.1 m/s
    state, outs = run_open_loop(start, 1.0, 1200.0, 2.0)
    assert outs[-1].velocity_mps == pytest.approx(-0.1, abs=1e-4)
    assert state.position_m < 1.0 - 0.15
    assert all(o.fault == FAULT_TENSION_ABOVE_STALL for o in outs)
    # just under stall it still reels in, slowly, with no fault
    state, outs = run_open_loop(start, 1.0, 900.0, 2.0)
    assert outs[-1].velocity_mps == pytest.approx(0.05, abs=1e-4)
    assert all(o.fault is None for o in outs)


def test_full_command_ends_exactly_at_full_stroke_and_survives_60_s():
    state, outs = run_open_loop(winch_initial_state(P, 0.0), 1.0, 200.0, 60.0, params=P)
    last = outs[-1]
    assert last.position_m == 1.30
    assert state.position_m == 1.30
    assert last.at_stroke_limit
    assert last.velocity_mps == 0.0
    assert last.motor_velocity_mps == 0.0
    assert max(o.position_m for o in outs) == 1.30
    values = np.array([[o.position_m, o.velocity_mps, o.motor_velocity_mps,
                        o.potentiometer_m] for o in outs])
    assert np.all(np.isfinite(values))
    # 1.3 m at 0.4 m/s + the lag: on the stop after ~3.35 s, and stays pressed there
    first = next(i for i, o in enumerate(outs) if o.at_stroke_limit) * DT
    assert first == pytest.approx(1.30 / 0.4 + 0.1, abs=0.02)
    assert all(o.at_stroke_limit for o in outs[round(3.5 / DT):])


def test_full_pay_out_ends_exactly_at_zero():
    state, outs = run_open_loop(winch_initial_state(P, 1.0), -1.0, 300.0, 10.0, params=P)
    assert state.position_m == 0.0
    assert outs[-1].at_stroke_limit and outs[-1].velocity_mps == 0.0
    assert min(o.position_m for o in outs) == 0.0


def test_no_stroke_limit_in_mid_stroke():
    _, outs = run_open_loop(winch_initial_state(QUIET, 0.2), 0.5, 100.0, 1.0)
    assert not any(o.at_stroke_limit for o in outs)


def pulled_in_and_stopped(params, position_m=0.3):
    """Pull in with no load, then let the motor stop: the play is taken up for pulling."""
    state = winch_initial_state(params, position_m)
    state, _ = run_open_loop(state, 0.5, 0.0, 1.0, params=params)
    state, _ = run_open_loop(state, 0.0, 0.0, 2.0, params=params)
    assert abs(state.motor_velocity_mps) < 1e-9
    assert state.backlash_offset_m == pytest.approx(-params.backlash_m / 2)
    return state


def reversal_dead_zone(params, dt=0.0002):
    """Reverse the motor; bracket the motor travel at which the line starts to move."""
    state = pulled_in_and_stopped(params)
    motor0, line0 = state.motor_position_m, state.position_m
    rng = np.random.default_rng(0)
    for _ in range(100_000):
        prev = state
        state, out = winch_step(state, -0.2, 0.0, params, dt, rng)
        if state.position_m < line0:
            return motor0 - prev.motor_position_m, motor0 - state.motor_position_m
    raise AssertionError('the line never moved')


@pytest.mark.parametrize('backlash_m', [0.005, 0.012])
def test_reversal_shows_a_dead_zone_of_backlash(backlash_m):
    params = WinchParams(pot_noise_sigma_m=0.0, backlash_m=backlash_m)
    still, moving = reversal_dead_zone(params)
    assert still <= backlash_m <= moving
    assert moving - still < 2e-5                 # one 0.2 ms step at <= 0.1 m/s


def test_line_stays_put_while_the_motor_crosses_the_play():
    state = pulled_in_and_stopped(QUIET)
    line0, motor0 = state.position_m, state.motor_position_m
    state, outs = run_open_loop(state, -0.2, 0.0, 0.1)
    motor_travel = motor0 - state.motor_position_m
    assert 0.002 < motor_travel < 0.005          # ~4 mm of the 5 mm play
    assert all(o.position_m == line0 and o.velocity_mps == 0.0 for o in outs)
    assert outs[-1].motor_velocity_mps < -0.05
    # without backlash the line follows at once
    tight = WinchParams(pot_noise_sigma_m=0.0, backlash_m=0.0)
    s = pulled_in_and_stopped(tight)
    _, out = winch_step(s, -0.2, 0.0, tight, 0.02, np.random.default_rng(0))
    assert out.velocity_mps < 0.0


def test_pulling_on_from_the_taken_up_play_has_no_dead_zone():
    state = pulled_in_and_stopped(QUIET)
    _, out = winch_step(state, 0.5, 0.0, QUIET, 0.02, np.random.default_rng(0))
    assert out.velocity_mps > 0.0


def test_potentiometer_noise_and_quantisation_as_configured():
    x = 0.6123
    state = winch_initial_state(P, x)
    state, outs = run_open_loop(state, 0.0, 0.0, 20_000 * DT, params=P, seed=42)
    assert state.position_m == x                       # no command, no load: line at rest
    readings = np.array([o.potentiometer_m for o in outs])
    lsb = 1.30 / 4095
    codes = readings / lsb
    np.testing.assert_allclose(codes, np.round(codes), atol=1e-6)
    # white noise through a fine quantiser: variance sigma^2 + lsb^2 / 12
    expected_sd = math.sqrt(0.0005 ** 2 + lsb ** 2 / 12)
    assert readings.std() == pytest.approx(expected_sd, rel=0.03)
    assert readings.mean() == pytest.approx(x, abs=4 * expected_sd / math.sqrt(readings.size))


def test_potentiometer_without_noise_is_the_rounded_code_and_clipped_to_the_span():
    lsb = QUIET.pot_lsb_m
    rng = np.random.default_rng(0)
    for x in (0.0, 0.1234567, 0.65, 1.2999, 1.30):
        reading = read_potentiometer_m(x, QUIET, rng)
        assert reading == round(x / lsb) * lsb
        assert abs(reading - x) <= lsb / 2 + 1e-15
    coarse = WinchParams(pot_noise_sigma_m=0.0, pot_adc_bits=8)
    assert coarse.pot_lsb_m == pytest.approx(1.30 / 255)
    assert read_potentiometer_m(0.0123, coarse, rng) == pytest.approx(2 * 1.30 / 255)
    # noisy readings never leave [0, full stroke]
    noisy = WinchParams(pot_noise_sigma_m=0.01)
    values = [read_potentiometer_m(x, noisy, rng) for x in (0.0, 1.3) for _ in range(500)]
    assert min(values) == 0.0 and max(values) == pytest.approx(1.30, abs=1e-12)


@pytest.mark.parametrize('command', [math.nan, math.inf, -math.inf, 1.0001, -1.5, 7,
                                     None, '0.5', True])
def test_bad_motor_command_is_refused_naming_the_input(command):
    with pytest.raises(ValueError, match='command'):
        winch_step(WinchState(), command, 100.0, P, DT, np.random.default_rng(0))


@pytest.mark.parametrize('tension', [math.nan, -1.0, math.inf])
def test_bad_tension_is_refused(tension):
    with pytest.raises(ValueError, match='line_tension_n'):
        winch_step(WinchState(), 0.5, tension, P, DT, np.random.default_rng(0))


@pytest.mark.parametrize('dt', [0.0, -0.01, math.nan])
def test_bad_dt_is_refused(dt):
    with pytest.raises(ValueError, match='dt'):
        winch_step(WinchState(), 0.5, 100.0, P, dt, np.random.default_rng(0))


def test_noise_needs_a_generator():
    with pytest.raises(ValueError, match='rng'):
        winch_step(WinchState(), 0.5, 100.0, P, DT, None)


def test_edges_of_the_command_range_are_accepted():
    for u in (-1.0, 1.0, 0, np.float64(0.3)):
        winch_step(WinchState(position_m=0.5), u, 100.0, P, DT, np.random.default_rng(0))


def test_reproducible_from_a_seed():
    start = winch_initial_state(P, 0.4)
    commands = np.sin(np.linspace(0.0, 20.0, 400))
    def run(seed):
        rng = np.random.default_rng(seed)
        s, pots = start, []
        for u in commands:
            s, out = winch_step(s, float(u), 250.0, P, 0.01, rng)
            pots.append(out.potentiometer_m)
        return s, pots
    a, b, c = run(7), run(7), run(8)
    assert a == b
    assert a[1] != c[1]
    assert a[0].position_m == c[0].position_m     # the noise is only in the reading


def test_parameter_validation_names_the_field():
    assert from_mapping(WinchParams, {'backlash_m': 0.01}).backlash_m == 0.01
    for bad, name in (({'capstan_radius_m': -0.04}, 'capstan_radius_m'),
                      ({'motor_time_constant_s': 0.0}, 'motor_time_constant_s'),
                      ({'pot_adc_bits': 0}, 'pot_adc_bits'),
                      ({'pot_adc_bits': 12.5}, 'pot_adc_bits'),
                      ({'max_line_rate_mps': float('nan')}, 'max_line_rate_mps'),
                      ({'backlash_m': 0.7}, 'backlash_m'),
                      ({'gear_ratio': 'fifty'}, 'gear_ratio'),
                      ({'stroke_m': 1.3}, 'stroke_m')):
        with pytest.raises(ParameterError) as err:
            from_mapping(WinchParams, bad)
        assert err.value.field_path == name
    with pytest.raises(ParameterError, match='pot_noise_sigma_m'):
        WinchParams(pot_noise_sigma_m=-0.001)
