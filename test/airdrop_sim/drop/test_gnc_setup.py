"""What a drop's guidance is set up with depends on the canopy measured on the model."""
from __future__ import annotations

import pytest

from airdrop_sim.drop.gnc_setup import (
    CARGO_DRIFT_DOWN_WIND_RATIO, DRIFT_DOWN_MARGIN_REF_SIGMA_MPS, SMALL_CANOPY_BRAKE_SYM_MAX,
    SMALL_CANOPY_DRIFT_DOWN_WIND_RATIO)
from airdrop_sim.drop.run import drop_setup
from airdrop_sim.drop.vehicle import DELTA_A_PLAN, vehicle_figures
from airdrop_sim.model.presets import load_params
from airdrop_sim.model.simulate import Plant
from airdrop_sim.scenario import load_scenario


@pytest.fixture(scope='module')
def configs():
    scenario = load_scenario('steady_wind')
    return {name: drop_setup(load_params(name), scenario) for name in ('snowflake', 'gpdas')}


@pytest.fixture(scope='module')
def guidance(configs):
    return {name: config.guidance for name, config in configs.items()}


def test_a_small_canopy_may_brake_deeper_on_its_final(guidance):
    """snowflake (turn radius ~35 m) reaches its final in wind too high for half brakes;
    gpdas (~230 m) keeps the guidance default."""
    small, cargo = guidance['snowflake'], guidance['gpdas']
    assert small.turn_radius_m < 100.0 <= cargo.turn_radius_m
    assert small.brake_sym_max == SMALL_CANOPY_BRAKE_SYM_MAX == 0.8
    assert cargo.brake_sym_max == 0.5


def test_the_calm_weave_is_the_cargo_canopys_and_the_close_crab_the_small_ones(guidance):
    small, cargo = guidance['snowflake'], guidance['gpdas']
    assert cargo.weave_final and cargo.weave_max_wind_mps == 2.0
    assert not small.weave_final
    assert small.crab_when_close and not cargo.crab_when_close


def test_a_small_canopy_drifts_down_from_a_lighter_wind(guidance):
    """snowflake engages the drift-down from 0.4 of its airspeed (at 0.7 its racetrack's
    downwind leg, flown in the lighter wind aloft, took it past the target first); gpdas
    from 0.7 (at 0.4 it lands a median 289 m off in turbulence, 101 m at 0.7)."""
    small, cargo = guidance['snowflake'], guidance['gpdas']
    assert small.drift_down_wind_ratio == SMALL_CANOPY_DRIFT_DOWN_WIND_RATIO == 0.4
    assert cargo.drift_down_wind_ratio == CARGO_DRIFT_DOWN_WIND_RATIO == 0.7


@pytest.mark.parametrize('name', ('snowflake', 'gpdas'))
def test_the_drift_downs_margins_are_sized_for_moderate_turbulence(guidance, name):
    """The upwind margins keep their length from a measured vertical-speed sigma of
    0.9 m/s (moderate turbulence measures 0.9-1.2 m/s) and shrink below it (light
    turbulence, 0.45-0.65 m/s)."""
    assert guidance[name].drift_down_margin_ref_sigma_mps \
        == DRIFT_DOWN_MARGIN_REF_SIGMA_MPS == 0.9


@pytest.mark.parametrize('name', ('snowflake', 'gpdas'))
def test_the_drift_down_alone_may_turn_on_the_stroke_beyond_the_plans_share(configs, name):
    """Everything is planned and flown on the turn rate of 0.6 of the asymmetric stroke
    (the calm and steady drops land as before, to the digit); the drift-down's heading
    loop may demand the full stroke's rate, and the turn controller gives it the stroke
    for demands beyond the plans' rate only (snowflake turbulent seeds 40-119: median
    33 m instead of 42 m)."""
    config = configs[name]
    g, turn = config.guidance, config.master.turn
    fig = vehicle_figures(Plant.build(load_params(name)),
                          0.5 * load_scenario('steady_wind').release.height_m)
    assert g.max_turn_rate_radps == g.turn_rate_limit_radps == fig.max_turn_rate_radps
    assert g.drift_down_turn_rate_limit_radps == fig.full_turn_rate_radps
    assert turn.turn_rate_limit_radps == config.master.turn_rate_limit_radps \
        == fig.full_turn_rate_radps > 1.3 * fig.max_turn_rate_radps
    assert turn.nominal_turn_rate_radps == fig.max_turn_rate_radps
    assert (turn.delta_a_nominal, turn.delta_a_max) == (DELTA_A_PLAN, 1.0) == (0.6, 1.0)
