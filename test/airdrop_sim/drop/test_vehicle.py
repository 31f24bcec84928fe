"""The vehicle figures guidance plans with, measured on each shipped preset's model."""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from airdrop_sim.drop.vehicle import rise_time_s, vehicle_figures
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.simulate import Plant

SHIPPED = ('cimsa_p1', 'gpdas', 'snowflake')


def test_the_rise_time_is_not_fooled_by_the_brake_steps_first_jolt():
    """A side-force jolt above 63 % at the step, a dip, then a first-order rise with a
    2-s time constant: the rise is the 2 s, not the jolt's 0 s."""
    t = np.arange(0.0, 40.0, 0.05)
    rate = 0.1 * (1.0 - np.exp(-t / 2.0))
    rate[:4] = [0.08, 0.07, 0.04, 0.01]
    assert rise_time_s(t, rate, 0.1) == pytest.approx(2.0, abs=0.05)


def test_a_rate_that_never_falls_below_63_percent_has_no_rise_time():
    t = np.arange(0.0, 40.0, 0.05)
    with pytest.raises(ValueError, match='never falls below 63 %'):
        rise_time_s(t, np.full_like(t, 0.1), 0.1)


@pytest.mark.parametrize('name', SHIPPED)
def test_every_shipped_canopy_turns_right_on_right_brake_with_a_real_lag(name):
    """CIMSA P1's brake step jolts its track past 63 % at once; measured on the first
    crossing its time constant was 0 s, which the turn controller refused, so no drop
    of it could be flown."""
    fig = vehicle_figures(Plant.build(load_params(name)), 600.0)
    assert fig.turn_rate_per_delta_a_radps > 0.0
    assert fig.max_turn_rate_radps > 0.0
    assert 0.5 < fig.turn_time_constant_s < 5.0


@pytest.mark.parametrize('name', SHIPPED)
def test_the_full_stroke_turns_faster_than_the_share_plans_count_on(name):
    """Plans count on 0.6 of the asymmetric stroke; the rest is the loops' reserve, worth
    something only if the canopy does turn faster on it (snowflake: 16 and 26 deg/s)."""
    plant = Plant.build(load_params(name))
    fig = vehicle_figures(plant, 600.0)
    assert 1.3 * fig.max_turn_rate_radps < fig.full_turn_rate_radps
    assert fig.full_turn_rate_radps <= 1.05 * fig.turn_rate_per_delta_a_radps
    assert vehicle_figures(plant, 600.0, delta_a_plan=1.0).max_turn_rate_radps == \
        pytest.approx(fig.full_turn_rate_radps)


def test_a_canopy_that_turns_left_on_right_brake_is_refused_by_name():
    params = load_params('snowflake')
    aero = dataclasses.replace(params.canopy.aero,
                               c_yaw_brake_asym=-params.canopy.aero.c_yaw_brake_asym,
                               c_roll_brake_asym=-params.canopy.aero.c_roll_brake_asym)
    reversed_steering = dataclasses.replace(
        params, canopy=dataclasses.replace(params.canopy, aero=aero))
    with pytest.raises(ValueError, match='must turn it right'):
        vehicle_figures(Plant.build(reversed_steering), 600.0)
