"""Allocation of (brake_sym, delta_a) to line pulls: exact pulls, saturation, rate limit."""
import math

import numpy as np
import pytest

from airdrop_gnc.control.allocation import (AllocationParams, AllocationState,
                                            allocate_fractions, allocation_step,
                                            pull_fractions)
from airdrop_sim.params_io import ParameterError

P = AllocationParams()          # 1.30 m stroke, 0.4 m/s
BIG_DT = 100.0                  # rate limit out of the way


@pytest.mark.parametrize('ds, da, priority, left, right, stroke_limited', [
    (0.3, 0.2, 'turn', 0.26, 0.52, False),         # feasible: exact inverse
    (0.5, -0.4, 'turn', 0.91, 0.39, False),
    (0.0, 0.0, 'turn', 0.0, 0.0, False),
    (0.0, 0.4, 'turn', 0.0, 0.52, True),           # no brake: one-sided pull, ds -> 0.2
    (0.0, -0.4, 'turn', 0.52, 0.0, True),
    (0.9, 0.4, 'turn', 0.78, 1.30, True),          # ds lowered to 0.8
    (0.9, 0.4, 'symmetric', 1.04, 1.30, True),     # da shrunk to 0.2
    (1.0, 0.5, 'symmetric', 1.30, 1.30, True),     # full flare: no turn left
    (0.1, 0.5, 'symmetric', 0.0, 0.26, True),      # da shrunk to 0.2
    (0.5, -1.5, 'turn', 1.30, 0.0, True),          # da clipped to -1
    (-0.2, 0.0, 'turn', 0.0, 0.0, True),           # ds clipped to 0
    (1.4, 0.0, 'symmetric', 1.30, 1.30, True),     # ds clipped to 1
])
def test_exact_pulls(ds, da, priority, left, right, stroke_limited):
    state, cmd = allocation_step(AllocationState(), ds, da, P, BIG_DT, priority)
    assert cmd.left_m == pytest.approx(left, abs=1e-12)
    assert cmd.right_m == pytest.approx(right, abs=1e-12)
    assert cmd.stroke_limited is stroke_limited
    assert cmd.saturated is stroke_limited and not cmd.rate_limited
    assert (state.left_m, state.right_m) == (cmd.left_m, cmd.right_m)


def test_feasible_requests_round_trip_through_the_model_convention():
    rng = np.random.default_rng(3)
    for _ in range(200):
        ds = rng.uniform(0, 1)
        room = 2 * min(ds, 1 - ds)
        da = rng.uniform(-room, room)
        for priority in ('turn', 'symmetric'):
            _, cmd = allocation_step(AllocationState(), ds, da, P, BIG_DT, priority)
            assert not cmd.saturated
            got_ds, got_da = pull_fractions(cmd, P)
            assert got_ds == pytest.approx(ds, abs=1e-12)
            assert got_da == pytest.approx(da, abs=1e-12)


def test_turn_priority_keeps_delta_a_and_symmetric_priority_keeps_delta_s():
    ds, da, _ = allocate_fractions(0.05, -0.6, 'turn')
    assert (ds, da) == pytest.approx((0.3, -0.6))
    ds, da, _ = allocate_fractions(0.05, -0.6, 'symmetric')
    assert (ds, da) == pytest.approx((0.05, -0.1))


def test_rate_limit_moves_both_lines_along_a_straight_line():
    state = AllocationState()
    pulls = []
    for _ in range(14):                        # target (0.65, 1.30) m, 0.1 m per 0.25 s
        state, cmd = allocation_step(state, 0.75, 0.5, P, 0.25)
        pulls.append((cmd.left_m, cmd.right_m, cmd.rate_limited))
    assert pulls[0][:2] == pytest.approx((0.05, 0.10))
    assert pulls[5][:2] == pytest.approx((0.30, 0.60))
    assert all(p[2] for p in pulls[:12])                   # 12 steps of 0.1 m on the right
    assert pulls[12][:2] == pytest.approx((0.65, 1.30))    # arrives on the 13th
    assert not pulls[12][2] and not pulls[13][2]
    for left, right, _ in pulls:
        assert right == pytest.approx(2 * left)            # the mix is kept on the way


def test_rate_limit_is_respected_over_random_steps():
    params = AllocationParams(max_line_rate_mps=0.3)
    rng = np.random.default_rng(11)
    state = AllocationState()
    for ds, da, dt in zip(rng.uniform(-0.2, 1.2, 500), rng.uniform(-1.2, 1.2, 500),
                          rng.uniform(0.01, 0.5, 500)):
        new, cmd = allocation_step(state, ds, da, params, dt)
        step = max(abs(new.left_m - state.left_m), abs(new.right_m - state.right_m))
        assert step <= 0.3 * dt * (1 + 1e-9)
        assert 0.0 <= cmd.left_m <= 1.30 and 0.0 <= cmd.right_m <= 1.30
        assert cmd.saturated == (cmd.stroke_limited or cmd.rate_limited)
        state = new


@pytest.mark.parametrize('ds, da, dt, name', [
    (math.nan, 0.0, 0.25, 'brake_sym'),
    (0.2, math.nan, 0.25, 'delta_a'),
    (0.2, math.inf, 0.25, 'delta_a'),
    (0.2, 0.1, 0.0, 'dt'),
    (0.2, 0.1, math.nan, 'dt'),
])
def test_non_finite_inputs_are_refused_by_name(ds, da, dt, name):
    with pytest.raises(ValueError, match=name):
        allocation_step(AllocationState(0.1, 0.2), ds, da, P, dt)


def test_unknown_priority_and_bad_params_are_refused():
    with pytest.raises(ValueError, match='priority'):
        allocation_step(AllocationState(), 0.2, 0.1, P, 0.25, priority='flare')
    with pytest.raises(ParameterError, match='full_stroke_m'):
        AllocationParams(full_stroke_m=0.0)
    with pytest.raises(ParameterError, match='max_line_rate_mps'):
        AllocationParams(max_line_rate_mps=math.nan)
