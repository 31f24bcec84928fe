"""Turn-rate controller on a first-order yaw-rate plant, anti-windup, limits, yaw rate."""
import math

import numpy as np
import pytest

from airdrop_gnc.control.turn_controller import (TurnControllerParams, TurnControllerState,
                                                 heading_hold_demand_radps, turn_step,
                                                 yaw_rate_ned_radps)
from airdrop_sim.model.rotations import euler_rates, quat_from_euler
from airdrop_sim.params_io import ParameterError, from_mapping

DT = 0.25   # the 4 Hz control rate
TAU_S = 1.0


def run_plant(params, k_true, demands, dt=DT, tau_s=TAU_S, r0=0.0, state=None):
    """Controller with a zero-order-held output on r' = (K delta_a - r) / tau (exact)."""
    decay = math.exp(-dt / tau_s)
    r, state = r0, state or TurnControllerState()
    rates, outputs, integrals = [], [], []
    for demand in demands:
        state, delta_a = turn_step(state, demand, r, params, dt)
        r = decay * r + (1.0 - decay) * k_true * delta_a
        rates.append(r)
        outputs.append(delta_a)
        integrals.append(state.integral_radps)
    return np.array(rates), np.array(outputs), np.array(integrals), state


def settling_time_s(rates, target, dt=DT, band=0.05):
    outside = np.nonzero(np.abs(rates - target) > band * abs(target))[0]
    return 0.0 if outside.size == 0 else (outside[-1] + 1) * dt


@pytest.mark.parametrize('k_nominal, k_true, tau_s, max_settle_s', [
    (0.12, 0.12, 1.0, 2.0),     # exact model (the first ticks saturate at delta_a 1)
    (0.12, 0.105, 1.0, 5.0),    # plant 12 % weaker: needs delta_a 0.95 of the 1.0 limit
    (0.12, 0.14, 1.0, 5.0),     # plant 17 % stronger
    (0.12, 0.14, 1.5, 5.0),     # ... and a slower yaw response than the model's 1 s
    (0.45, 0.45, 1.0, 2.0),     # Snowflake-class gain, linear throughout
    (0.45, 0.38, 1.0, 5.0),
    (0.45, 0.53, 1.0, 5.0),
])
def test_tracks_a_0p1_radps_step_within_5_percent_in_under_5_s(k_nominal, k_true, tau_s,
                                                               max_settle_s):
    params = TurnControllerParams(turn_rate_per_delta_a_radps=k_nominal)
    demands = np.full(int(20 / DT), 0.1)
    rates, outputs, _, _ = run_plant(params, k_true, demands, tau_s=tau_s)
    assert settling_time_s(rates, 0.1) < max_settle_s
    assert rates[-1] == pytest.approx(0.1, abs=2e-4)          # integrator removes the error
    assert outputs[-1] == pytest.approx(0.1 / k_true, rel=3e-3)
    assert rates.max() < 0.1 * 1.08                            # bounded overshoot
    assert np.all(np.abs(outputs) <= 1.0)


def test_with_the_right_model_the_response_is_the_reference_model_exactly():
    # Linear case (no saturation): r_k = (1 - p^k) d with p = a - (1 - a) kp, and the
    # integrator never moves, so there is no overshoot at all.
    params = TurnControllerParams(turn_rate_per_delta_a_radps=0.45)
    rates, _, integrals, _ = run_plant(params, 0.45, np.full(40, 0.1))
    a = math.exp(-DT / TAU_S)
    pole = a - (1 - a) * params.kp
    expected = 0.1 * (1 - pole ** np.arange(1, 41))
    np.testing.assert_allclose(rates, expected, rtol=0, atol=1e-12)
    assert np.max(np.abs(integrals)) < 1e-12
    assert pole == pytest.approx(0.5576, abs=1e-4)       # 95 % after 5 ticks = 1.25 s


def test_a_plain_pi_on_the_same_plant_would_overshoot():
    # What the reference model avoids: integrating the raw error over the transient.
    k, kp, ki = 0.45, 1.0, 1.0
    decay = math.exp(-DT / TAU_S)
    r, integral, peak = 0.0, 0.0, 0.0
    for _ in range(80):
        e = 0.1 - r
        integral += ki * e * DT
        r = decay * r + (1 - decay) * k * ((0.1 + kp * e + integral) / k)
        peak = max(peak, r)
    ours, *_ = run_plant(TurnControllerParams(turn_rate_per_delta_a_radps=k), k,
                         np.full(80, 0.1))
    assert peak > 0.1 * 1.15
    assert ours.max() <= 0.1 + 1e-12


def test_feed_forward_alone_gives_the_nominal_brake():
    params = TurnControllerParams(kp=0.0, ki_per_s=0.0)
    _, delta_a = turn_step(TurnControllerState(), 0.06, 0.0, params, DT)   # error 0.06
    assert delta_a == pytest.approx(0.06 / 0.12)


def test_no_windup_after_a_long_saturated_stretch():
    # delta_a_max 0.5: authority 0.12 * 0.5 = 0.06 rad/s < the 0.14 rad/s demand: 30 s
    # stuck on the limit.  Then a demand within reach (0.04 rad/s = delta_a 0.33).
    params = TurnControllerParams(delta_a_max=0.5)
    k_true = 0.12
    sat_demands = np.full(int(30 / DT), 0.14)
    rates, outputs, integrals, state = run_plant(params, k_true, sat_demands)
    assert np.all(outputs == pytest.approx(0.5))                  # stuck on the limit
    assert np.all(np.abs(integrals) <= 0.12 * 0.5 + 1e-12)         # clamped integrator
    assert rates[-1] == pytest.approx(0.06, rel=1e-6)
    after, outputs2, _, _ = run_plant(params, k_true, np.full(int(15 / DT), 0.04),
                                      r0=rates[-1], state=state)
    assert outputs2[0] < 0.5                                       # leaves at once
    assert settling_time_s(after, 0.04) < 2.0
    assert after.min() > 0.04 * 0.95                               # no undershoot

    # The same run with a plain PI (no clamp, no conditional integration) winds up and
    # stays on the limit for seconds after the demand has dropped: the test can fail.
    def plain(demands, r, integral):
        decay = math.exp(-DT / TAU_S)
        rs, us = [], []
        for d in demands:
            e = d - r
            integral += params.ki_per_s * e * DT
            u = min(0.5, max(-0.5, (d + params.kp * e + integral) / 0.12))
            r = decay * r + (1 - decay) * k_true * u
            rs.append(r)
            us.append(u)
        return np.array(rs), np.array(us), r, integral
    _, _, r_end, i_end = plain(sat_demands, 0.0, 0.0)
    rs_plain, us_plain, _, _ = plain(np.full(int(15 / DT), 0.04), r_end, i_end)
    assert np.count_nonzero(us_plain >= 0.5) * DT > 3.0
    assert settling_time_s(rs_plain, 0.04) > 5.0


def test_without_measurement_it_runs_feed_forward_with_the_integrator_held():
    params = TurnControllerParams()
    state = TurnControllerState(integral_radps=0.012, reference_radps=0.0)
    state, delta_a = turn_step(state, 0.06, None, params, DT)
    assert delta_a == pytest.approx((0.06 + 0.012) / 0.12)
    assert state.integral_radps == 0.012 and state.reference_radps == 0.06


def test_output_always_within_limits_for_random_inputs():
    params = TurnControllerParams(delta_a_max=0.6)
    rng = np.random.default_rng(2)
    state = TurnControllerState()
    for demand, measured, dt in zip(rng.normal(0, 1.0, 2000), rng.normal(0, 1.0, 2000),
                                    rng.uniform(0.01, 1.0, 2000)):
        state, delta_a = turn_step(state, demand, measured, params, dt)
        assert -0.6 <= delta_a <= 0.6
        assert abs(state.integral_radps) <= 0.12 * 0.6 + 1e-12


RESERVE = dict(delta_a_max=1.0, delta_a_nominal=0.6, nominal_turn_rate_radps=0.07,
               turn_rate_limit_radps=0.12)


def test_demands_within_the_nominal_rate_keep_to_the_nominal_stroke():
    """A 0.07 rad/s step on a plant 30 % weaker than the model: the loop pushes for more
    than the nominal 0.6 of the stroke and is held there, exactly as a controller whose
    stroke ends at 0.6, down to the integrator's clamp."""
    reserve = TurnControllerParams(**RESERVE)
    capped = TurnControllerParams(delta_a_max=0.6, turn_rate_limit_radps=0.12)
    demands = np.full(int(20 / DT), 0.07)
    got = run_plant(reserve, 0.084, demands)
    want = run_plant(capped, 0.084, demands)
    assert got[1].max() == pytest.approx(0.6)
    for a, b in zip(got[:3], want[:3]):
        np.testing.assert_array_equal(a, b)


def test_a_demand_beyond_the_nominal_rate_may_use_the_whole_stroke():
    """0.11 rad/s needs 0.92 of the stroke: the reserve flies it; a stroke ending at 0.6
    would saturate at 0.072 rad/s."""
    params = TurnControllerParams(**RESERVE)
    rates, outputs, integrals, _ = run_plant(params, 0.12, np.full(int(10 / DT), 0.11))
    assert outputs.max() > 0.9 and outputs.max() <= 1.0
    assert rates[-1] == pytest.approx(0.11, rel=0.02)
    capped = run_plant(TurnControllerParams(delta_a_max=0.6, turn_rate_limit_radps=0.12),
                       0.12, np.full(int(10 / DT), 0.11))
    assert capped[0][-1] == pytest.approx(0.072, rel=0.01)


def test_a_nominal_stroke_beyond_the_whole_one_is_the_whole_one():
    params = TurnControllerParams(delta_a_max=0.5, delta_a_nominal=0.8,
                                  nominal_turn_rate_radps=0.12, kp=0.0, ki_per_s=0.0)
    _, delta_a = turn_step(TurnControllerState(), 0.1, 0.0, params, DT)
    assert delta_a == 0.5


def test_demand_is_clipped_to_the_turn_rate_limit():
    params = TurnControllerParams(kp=0.0, ki_per_s=0.0, turn_rate_limit_radps=0.05)
    _, delta_a = turn_step(TurnControllerState(), 0.5, 0.0, params, DT)
    assert delta_a == pytest.approx(0.05 / 0.12)


@pytest.mark.parametrize('args, name', [
    ((math.nan, 0.0, DT), 'demand_radps'),
    ((0.0, math.inf, DT), 'measured_radps'),
    ((0.0, 0.0, 0.0), 'dt'),
    ((0.0, 0.0, math.nan), 'dt'),
])
def test_bad_inputs_are_refused_by_name(args, name):
    with pytest.raises(ValueError, match=name):
        turn_step(TurnControllerState(), *args[:2], TurnControllerParams(), args[2])


def test_params_are_validated():
    with pytest.raises(ParameterError, match='delta_a_max'):
        TurnControllerParams(delta_a_max=1.5)
    with pytest.raises(ParameterError, match='turn_rate_per_delta_a_radps'):
        from_mapping(TurnControllerParams, {'turn_rate_per_delta_a_radps': -0.1})


def test_heading_hold_takes_the_short_way_and_is_limited():
    params = TurnControllerParams()
    # heading 10 deg, demand 350 deg: 20 deg to the left -> negative (left) turn
    rate = heading_hold_demand_radps(math.radians(350), math.radians(10), params)
    assert rate == pytest.approx(-0.3 * math.radians(20))
    assert heading_hold_demand_radps(math.radians(90), 0.0, params) == pytest.approx(0.14)
    assert heading_hold_demand_radps(0.0, math.radians(90), params) == pytest.approx(-0.14)


def test_yaw_rate_matches_the_euler_rate_kinematics():
    rng = np.random.default_rng(7)
    for _ in range(50):
        roll, pitch, yaw = rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), rng.uniform(-3, 3)
        rates = rng.normal(0, 0.3, 3)
        expected = euler_rates(roll, pitch, rates)[2]
        got = yaw_rate_ned_radps(quat_from_euler(roll, pitch, yaw), rates)
        assert got == pytest.approx(expected, abs=1e-12)
    # level: the yaw rate is the body r
    assert yaw_rate_ned_radps([1, 0, 0, 0], [0.3, -0.2, 0.05]) == pytest.approx(0.05)
    assert yaw_rate_ned_radps([1, 0, 0, 0], [0, 0, math.nan]) is None
    assert yaw_rate_ned_radps(quat_from_euler(0, math.pi / 2, 0), [0, 0, 0.1]) is None
