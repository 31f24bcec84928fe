"""Strapdown IMU in the payload: 3-axis gyro and accelerometer in the payload FRD frame.

Measurement model at each epoch t_k (the IMU frame is the payload FRD frame; no
misalignment or scale-factor error):

    gyro  = Q_g( w_frd + b_g + [t_k >= t_step] db_g + sigma_g n )
    accel = Q_a( f_frd + alpha x r + w x (w x r) + b_a + sigma_a n )

* w_frd, f_frd: truth body rates [rad/s] and specific force R^T (a - g) [m/s^2] at the
  payload mass centre (`PayloadTruth`); r is the optional lever arm from the mass
  centre to the IMU [m, FRD], alpha the angular acceleration;
* sigma = noise density [unit/sqrt(Hz)] x sqrt(rate_hz): white noise sampled at the
  output rate (the anti-alias filter band-limits it to the Nyquist frequency);
* b: bias, drawn N(0, initial sigma^2) per axis at start, then a random walk
  b += K sqrt(dt) n (K [unit/sqrt(s)]) between samples;
* db_g: optional gyro bias step at ``gyro_bias_step_time_s`` (a fault; off by default);
* Q: rounding to the quantisation step, then clipping to +-full scale.

The truth is sampled at the epoch (no averaging over the output period).

Default figures: high-end industrial MEMS, the bottom of the tactical band (ADIS16470 /
ADIS16505 class rather than the consumer BMI088 / ICM-42688 the ETH hardware flies).
They are recalled data-sheet orders of magnitude [M], not a data sheet:

* gyro noise 8.7e-5 rad/s/sqrt(Hz) = 0.005 deg/s/sqrt(Hz), i.e. angle random walk
  0.3 deg/sqrt(h); sigma 0.05 deg/s at 100 Hz;
* gyro turn-on bias sigma 1e-3 rad/s (0.06 deg/s, ~200 deg/h: what is left after factory
  calibration without re-zeroing on the ground); bias random walk 2e-6 rad/s/sqrt(s)
  (~24 deg/h/sqrt(h): ~10 deg/h after a 10-minute descent, the order of the in-run
  bias stability of this class);
* accelerometer noise 6e-4 m/s^2/sqrt(Hz) (~60 ug/sqrt(Hz), velocity random walk
  0.036 m/s/sqrt(h)); turn-on bias sigma 0.02 m/s^2 (2 mg); bias random walk
  1e-5 m/s^2/sqrt(s);
* full scale +-2000 deg/s and +-16 g with 20-bit resolution (0.0038 deg/s and
  3e-4 m/s^2 per count); rate 100 Hz, no latency, no dropouts.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airdrop_sim.model.kinematics import PayloadTruth
from airdrop_sim.params_io import validate

from ._common import (
    Schedule, digitise, enqueue, frozen_array, is_due, mark_sampled, new_schedule, param,
    release)

__all__ = ['ImuParams', 'ImuSample', 'ImuState', 'initial_state', 'step']

STANDARD_GRAVITY_MPS2 = 9.80665
_FULL_SCALE_GYRO_RADPS = math.radians(2000.0)
_FULL_SCALE_ACCEL_MPS2 = 16.0 * STANDARD_GRAVITY_MPS2
_COUNTS_20_BIT = 2.0 ** 19          # counts per full scale (signed 20-bit)


@dataclass(frozen=True)
class ImuParams:
    """IMU error model; every field has a default (see the module docstring).

    Attributes:
        rate_hz: output rate [Hz].
        gyro_noise_density_radps_per_rthz: gyro white noise [rad/s/sqrt(Hz)].
        gyro_bias_initial_sigma_radps: per-axis turn-on bias sigma [rad/s].
        gyro_bias_random_walk_radps_per_rts: bias random walk [rad/s/sqrt(s)].
        gyro_quantisation_radps: output step [rad/s] (0: none).
        gyro_range_radps: full scale, outputs clip at +- this [rad/s].
        accel_noise_density_mps2_per_rthz: accelerometer white noise [m/s^2/sqrt(Hz)].
        accel_bias_initial_sigma_mps2: per-axis turn-on bias sigma [m/s^2].
        accel_bias_random_walk_mps2_per_rts: bias random walk [m/s^2/sqrt(s)].
        accel_quantisation_mps2: output step [m/s^2] (0: none).
        accel_range_mps2: full scale [m/s^2].
        lever_arm_frd_m: payload mass centre -> IMU, payload FRD [m].
        latency_s: delay from epoch to delivery [s].
        dropout_probability: chance that a sample is lost [-].
        gyro_bias_step_time_s: fault: time from which the bias step applies [s].
        gyro_bias_step_frd_radps: fault: bias step added from that time [rad/s, FRD];
            zero (the default) disables the fault.
    """

    rate_hz: float = param(100.0, gt=0.0)
    gyro_noise_density_radps_per_rthz: float = param(8.7e-5, ge=0.0)
    gyro_bias_initial_sigma_radps: float = param(1.0e-3, ge=0.0)
    gyro_bias_random_walk_radps_per_rts: float = param(2.0e-6, ge=0.0)
    gyro_quantisation_radps: float = param(_FULL_SCALE_GYRO_RADPS / _COUNTS_20_BIT, ge=0.0)
    gyro_range_radps: float = param(_FULL_SCALE_GYRO_RADPS, gt=0.0)
    accel_noise_density_mps2_per_rthz: float = param(6.0e-4, ge=0.0)
    accel_bias_initial_sigma_mps2: float = param(0.02, ge=0.0)
    accel_bias_random_walk_mps2_per_rts: float = param(1.0e-5, ge=0.0)
    accel_quantisation_mps2: float = param(_FULL_SCALE_ACCEL_MPS2 / _COUNTS_20_BIT, ge=0.0)
    accel_range_mps2: float = param(_FULL_SCALE_ACCEL_MPS2, gt=0.0)
    lever_arm_frd_m: tuple[float, float, float] = param((0.0, 0.0, 0.0), length=3)
    latency_s: float = param(0.0, ge=0.0)
    dropout_probability: float = param(0.0, ge=0.0, le=1.0)
    gyro_bias_step_time_s: float = param(0.0)
    gyro_bias_step_frd_radps: tuple[float, float, float] = param((0.0, 0.0, 0.0), length=3)

    def __post_init__(self) -> None:
        validate(self)

    @classmethod
    def ideal(cls, rate_hz: float = 100.0) -> ImuParams:
        """No noise, bias, quantisation, latency or dropouts (full scale kept)."""
        return cls(rate_hz=rate_hz, gyro_noise_density_radps_per_rthz=0.0,
                   gyro_bias_initial_sigma_radps=0.0, gyro_bias_random_walk_radps_per_rts=0.0,
                   gyro_quantisation_radps=0.0, accel_noise_density_mps2_per_rthz=0.0,
                   accel_bias_initial_sigma_mps2=0.0, accel_bias_random_walk_mps2_per_rts=0.0,
                   accel_quantisation_mps2=0.0)


@dataclass(frozen=True, eq=False)
class ImuSample:
    """One IMU output, valid at ``t_s`` (payload FRD frame).

    Attributes:
        t_s: epoch the sample is valid at [s].
        angular_velocity_frd_radps: measured body rates [rad/s].
        specific_force_frd_mps2: measured specific force [m/s^2]; (0, 0, -g) at rest level.
    """

    t_s: float
    angular_velocity_frd_radps: np.ndarray
    specific_force_frd_mps2: np.ndarray


@dataclass(frozen=True, eq=False)
class ImuState:
    """Biases (without the fault step) and the sample schedule."""

    gyro_bias_frd_radps: np.ndarray
    accel_bias_frd_mps2: np.ndarray
    schedule: Schedule


def initial_state(params: ImuParams, rng: np.random.Generator, t0_s: float = 0.0) -> ImuState:
    """Draw the turn-on biases; the first sample is taken at ``t0_s``."""
    n = rng.standard_normal(6)
    return ImuState(
        gyro_bias_frd_radps=frozen_array(params.gyro_bias_initial_sigma_radps * n[:3]),
        accel_bias_frd_mps2=frozen_array(params.accel_bias_initial_sigma_mps2 * n[3:]),
        schedule=new_schedule(t0_s))


def step(state: ImuState, truth: PayloadTruth, params: ImuParams,
         rng: np.random.Generator) -> tuple[ImuState, list[ImuSample]]:
    """Advance the IMU to the loop step of ``truth``; return the samples delivered now.

    ``rng`` is only drawn from when a sample is due (a fixed number of draws per epoch,
    dropped or not, so a seed gives the same stream whatever the dropout setting).
    """
    t_s = float(truth.t_s)
    schedule = state.schedule
    if is_due(schedule, t_s, params.rate_hz):
        root_dt = math.sqrt(max(t_s - schedule.last_epoch_s, 0.0))
        n = rng.standard_normal(12)
        keep = rng.random() >= params.dropout_probability
        gyro_bias = (state.gyro_bias_frd_radps
                     + params.gyro_bias_random_walk_radps_per_rts * root_dt * n[0:3])
        accel_bias = (state.accel_bias_frd_mps2
                      + params.accel_bias_random_walk_mps2_per_rts * root_dt * n[3:6])
        root_rate = math.sqrt(params.rate_hz)

        rates = np.asarray(truth.rates_frd_radps, float)
        omega = rates + gyro_bias + params.gyro_noise_density_radps_per_rthz * root_rate * n[6:9]
        if t_s >= params.gyro_bias_step_time_s - 1e-6 / params.rate_hz:
            omega = omega + np.asarray(params.gyro_bias_step_frd_radps)

        force = np.asarray(truth.specific_force_frd_mps2, float)
        if any(params.lever_arm_frd_m):
            r = np.asarray(params.lever_arm_frd_m)
            force = (force + np.cross(truth.angular_acceleration_frd_radps2, r)
                     + np.cross(rates, np.cross(rates, r)))
        force = force + accel_bias + params.accel_noise_density_mps2_per_rthz * root_rate * n[9:12]

        schedule = mark_sampled(schedule, t_s, params.rate_hz)
        if keep:
            sample = ImuSample(
                t_s=t_s,
                angular_velocity_frd_radps=frozen_array(digitise(
                    omega, params.gyro_quantisation_radps, params.gyro_range_radps)),
                specific_force_frd_mps2=frozen_array(digitise(
                    force, params.accel_quantisation_mps2, params.accel_range_mps2)))
            schedule = enqueue(schedule, t_s + params.latency_s, sample)
        state = ImuState(gyro_bias_frd_radps=frozen_array(gyro_bias),
                         accel_bias_frd_mps2=frozen_array(accel_bias), schedule=schedule)
    schedule, delivered = release(state.schedule, t_s, params.rate_hz)
    if schedule is not state.schedule:
        state = ImuState(state.gyro_bias_frd_radps, state.accel_bias_frd_mps2, schedule)
    return state, delivered
