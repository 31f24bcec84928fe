"""Sensor models: IMU, GNSS, barometer, magnetometer (noise, bias, latency, dropouts).

Each sensor module has ``<Sensor>Params`` (frozen, validated, every field defaulted),
a ``<Sensor>Sample`` output, a ``<Sensor>State``, ``initial_state(params, rng, t0_s)``
and ``step(state, truth, params, rng) -> (state, samples delivered now)`` (the baro
also takes ``ground_altitude_m``). The simulation loop calls ``step`` every integration
step with the current `PayloadTruth`; each sensor samples at its own rate and delivers
after its latency. ``suite`` steps all four from one seed.
"""
from .baro import BaroParams, BaroSample, BaroState
from .gnss import GnssParams, GnssSample, GnssState
from .imu import ImuParams, ImuSample, ImuState
from .magnetometer import MagnetometerParams, MagnetometerState, MagSample
from .suite import (
    SENSOR_KINDS, SensorReadings, SensorSuite, SensorSuiteParams, SensorSuiteState,
    initial_suite_state, sensor_generators, step_suite)

__all__ = [
    'BaroParams',
    'BaroSample',
    'BaroState',
    'GnssParams',
    'GnssSample',
    'GnssState',
    'ImuParams',
    'ImuSample',
    'ImuState',
    'MagSample',
    'MagnetometerParams',
    'MagnetometerState',
    'SENSOR_KINDS',
    'SensorReadings',
    'SensorSuite',
    'SensorSuiteParams',
    'SensorSuiteState',
    'initial_suite_state',
    'sensor_generators',
    'step_suite',
]
