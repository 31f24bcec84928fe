"""The navigation filter of a drop is tuned to the scenario's sensor data sheet."""
from __future__ import annotations

import dataclasses

import pytest

from airdrop_sim.drop.gnc_setup import nav_params
from airdrop_sim.environment import isa_density_kgpm3
from airdrop_sim.scenario import load_scenario
from airdrop_sim.sensors.baro import BaroParams
from airdrop_sim.sensors.gnss import GnssParams


def _with_sensors(scenario, ground_m=0.0, **baro):
    sensors = dataclasses.replace(
        scenario.sensors, baro=BaroParams(**baro),
        gnss=GnssParams(rate_hz=10.0, position_correlation_time_s=60.0))
    zone = dataclasses.replace(scenario.drop_zone, ground_altitude_m=ground_m)
    return dataclasses.replace(scenario, sensors=sensors, drop_zone=zone)


def test_the_baro_figures_become_metres_at_the_drop_zone():
    """20 Pa of turn-on bias and 0.3 Pa/sqrt(s) of drift: 1.66 m and 0.025 m/sqrt(s) at sea
    level (12.0 Pa/m), more metres at a 2000 m drop zone (thinner air)."""
    calm = load_scenario('calm')
    sea = nav_params(_with_sensors(calm))
    assert sea.baro_reference == 'drop_zone'
    assert sea.init_baro_bias_sigma_m == pytest.approx(1.665, abs=0.002)
    assert sea.baro_bias_walk_m_rts == pytest.approx(0.02497, abs=1e-4)
    high = nav_params(_with_sensors(calm, ground_m=2000.0))
    ratio = isa_density_kgpm3(0.0) / isa_density_kgpm3(2000.0)
    assert high.init_baro_bias_sigma_m == pytest.approx(sea.init_baro_bias_sigma_m * ratio)
    assert high.ground_altitude_msl_m == 2000.0


def test_a_fixed_baro_bias_widens_the_prior_and_the_gnss_timing_is_the_receivers():
    p = nav_params(_with_sensors(load_scenario('calm'), bias_pa=15.0, bias_initial_sigma_pa=20.0))
    assert p.init_baro_bias_sigma_m == pytest.approx(25.0 / (isa_density_kgpm3(0.0) * 9.80665))
    assert (p.gnss_rate_hz, p.gnss_vertical_error_time_s) == (10.0, 60.0)


def test_a_perfect_barometer_still_gets_a_positive_prior():
    p = nav_params(_with_sensors(load_scenario('calm'), bias_initial_sigma_pa=0.0,
                                 bias_drift_pa_per_rts=0.0))
    assert p.init_baro_bias_sigma_m == pytest.approx(0.1)
    assert p.baro_bias_walk_m_rts == 0.0
