"""Sensor parameters: defaults from an empty mapping, round trip through YAML, and a bad
value failing with a ParameterError that names the field."""
from __future__ import annotations

import math

import pytest
import yaml

from airdrop_sim.params_io import ParameterError, from_mapping, to_mapping
from airdrop_sim.sensors import (
    BaroParams, GnssParams, ImuParams, MagnetometerParams, SensorSuiteParams)

ALL = (ImuParams, GnssParams, BaroParams, MagnetometerParams, SensorSuiteParams)


@pytest.mark.parametrize('cls', ALL)
def test_empty_mapping_gives_the_defaults(cls):
    assert from_mapping(cls, {}) == cls()


@pytest.mark.parametrize('cls', ALL)
def test_yaml_round_trip(cls):
    text = yaml.safe_dump(to_mapping(cls()))
    assert from_mapping(cls, yaml.safe_load(text)) == cls()


def test_default_figures():
    p = SensorSuiteParams()
    assert (p.imu.rate_hz, p.gnss.rate_hz, p.baro.rate_hz, p.magnetometer.rate_hz) == (
        100.0, 5.0, 25.0, 50.0)
    assert p.imu.gyro_range_radps == pytest.approx(math.radians(2000.0))
    assert p.imu.accel_range_mps2 == pytest.approx(16 * 9.80665)
    assert p.gnss.position_sigma_m == pytest.approx((1.53, 3.04), abs=0.01)
    assert p.gnss.latency_s == 0.1 and p.imu.latency_s == 0.0
    assert 3.0 <= p.baro.pressure_noise_sigma_pa <= 6.0
    assert all(getattr(p, k).dropout_probability == 0.0
               for k in ('imu', 'gnss', 'baro', 'magnetometer'))
    assert p.gnss.outage_duration_s == 0.0


def test_partial_mapping_keeps_other_defaults():
    p = from_mapping(SensorSuiteParams, {'gnss': {'rate_hz': 10, 'latency_s': 0.05}})
    assert p.gnss.rate_hz == 10.0 and p.gnss.latency_s == 0.05
    assert p.gnss.horizontal_velocity_sigma_mps == GnssParams().horizontal_velocity_sigma_mps
    assert p.imu == ImuParams()


@pytest.mark.parametrize('data, field_path', [
    ({'imu': {'rate_hz': -100.0}}, 'imu.rate_hz'),
    ({'imu': {'rate_hz': 0}}, 'imu.rate_hz'),
    ({'gnss': {'horizontal_position_white_sigma_m': float('nan')}},
     'gnss.horizontal_position_white_sigma_m'),
    ({'gnss': {'position_correlation_time_s': 0.0}}, 'gnss.position_correlation_time_s'),
    ({'baro': {'pressure_noise': 4.0}}, 'baro.pressure_noise'),
    ({'baro': {'latency_s': -0.01}}, 'baro.latency_s'),
    ({'magnetometer': {'earth_field_ned_t': [2e-5, 0.0]}}, 'magnetometer.earth_field_ned_t'),
    ({'magnetometer': {'noise_sigma_t': 'small'}}, 'magnetometer.noise_sigma_t'),
    ({'imu': {'dropout_probability': 1.5}}, 'imu.dropout_probability'),
    ({'imu': {'lever_arm_frd_m': [0.0, float('inf'), 0.0]}}, 'imu.lever_arm_frd_m[1]'),
    ({'gps': {}}, 'gps'),
])
def test_bad_mapping_names_the_field(data, field_path):
    with pytest.raises(ParameterError) as err:
        from_mapping(SensorSuiteParams, data)
    assert err.value.field_path == field_path
    assert str(err.value).startswith(field_path)


@pytest.mark.parametrize('cls, kwargs, field_path', [
    (ImuParams, {'rate_hz': -1.0}, 'rate_hz'),
    (GnssParams, {'vertical_velocity_sigma_mps': float('nan')}, 'vertical_velocity_sigma_mps'),
    (BaroParams, {'quantisation_pa': -1.0}, 'quantisation_pa'),
    (MagnetometerParams, {'range_t': 0.0}, 'range_t'),
])
def test_direct_construction_is_validated_too(cls, kwargs, field_path):
    with pytest.raises(ParameterError) as err:
        cls(**kwargs)
    assert err.value.field_path == field_path


def test_suite_params_refuse_a_wrong_type():
    with pytest.raises(ParameterError) as err:
        SensorSuiteParams(gnss={'rate_hz': 5.0})
    assert err.value.field_path == 'gnss'
