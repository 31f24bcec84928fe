"""3-axis magnetometer in the payload (payload FRD frame).

Measurement model at each epoch t_k:

    field_frd = Q( R^T B_ned + b_hard + sigma n )

* R: payload FRD -> NED rotation of the truth quaternion (scalar first);
* B_ned: the Earth field in the drop-zone NED frame, a constant over a drop zone.
  The default (2.0e-5, 0, 4.5e-5) T is a mid-latitude field (|B| = 49 uT, inclination
  66 deg: central Europe or the northern United States), with the declination folded
  into the north axis, so "north" here is magnetic north;
* b_hard: hard-iron bias (payload electronics, batteries, servos), a fixed part
  ``hard_iron_bias_frd_t`` plus a random residual of the calibration drawn at start;
* Q: rounding to the quantisation step, then clipping to +- full scale.

Default figures (LIS3MDL / IST8310 class at +-4 gauss; recollection [M]): 50 Hz; noise
0.3 uT per axis (about 0.9 deg of heading per sample against the 20 uT horizontal
field); hard-iron residual 0.5 uT per axis after calibration (up to ~1.4 deg of
heading); 1.46e-8 T per count (6842 LSB/gauss); full scale 4e-4 T.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airdrop_sim.model.accelerate import best
from airdrop_sim.model.kinematics import PayloadTruth
from airdrop_sim.params_io import validate

from ._common import (
    Schedule, digitise, enqueue, frozen_array, is_due, mark_sampled, new_schedule, param,
    release)

__all__ = ['MagSample', 'MagnetometerParams', 'MagnetometerState', 'initial_state', 'step']


@dataclass(frozen=True)
class MagnetometerParams:
    """Magnetometer error model; every field has a default (see the module docstring).

    Attributes:
        rate_hz: output rate [Hz].
        earth_field_ned_t: Earth magnetic field in NED [T].
        noise_sigma_t: white noise per axis per sample [T].
        hard_iron_bias_frd_t: fixed hard-iron bias [T, FRD].
        hard_iron_initial_sigma_t: per-axis random hard-iron residual [T].
        quantisation_t: output step [T] (0: none).
        range_t: full scale, outputs clip at +- this [T].
        latency_s: epoch to delivery [s].
        dropout_probability: chance that a sample is lost [-].
    """

    rate_hz: float = param(50.0, gt=0.0)
    earth_field_ned_t: tuple[float, float, float] = param((2.0e-5, 0.0, 4.5e-5), length=3)
    noise_sigma_t: float = param(3.0e-7, ge=0.0)
    hard_iron_bias_frd_t: tuple[float, float, float] = param((0.0, 0.0, 0.0), length=3)
    hard_iron_initial_sigma_t: float = param(5.0e-7, ge=0.0)
    quantisation_t: float = param(1.0e-4 / 6842.0, ge=0.0)
    range_t: float = param(4.0e-4, gt=0.0)
    latency_s: float = param(0.0, ge=0.0)
    dropout_probability: float = param(0.0, ge=0.0, le=1.0)

    def __post_init__(self) -> None:
        validate(self)

    @classmethod
    def ideal(cls, rate_hz: float = 50.0) -> MagnetometerParams:
        """No noise, hard iron, quantisation, latency or dropouts (same Earth field)."""
        return cls(rate_hz=rate_hz, noise_sigma_t=0.0, hard_iron_initial_sigma_t=0.0,
                   quantisation_t=0.0)


@dataclass(frozen=True, eq=False)
class MagSample:
    """One magnetometer output, valid at ``t_s``.

    Attributes:
        t_s: epoch [s].
        field_frd_t: measured magnetic field in payload FRD [T].
    """

    t_s: float
    field_frd_t: np.ndarray


@dataclass(frozen=True, eq=False)
class MagnetometerState:
    """Total hard-iron bias (fixed + drawn residual) [T, FRD] and the sample schedule."""

    hard_iron_frd_t: np.ndarray
    schedule: Schedule


def initial_state(params: MagnetometerParams, rng: np.random.Generator,
                  t0_s: float = 0.0) -> MagnetometerState:
    """Draw the hard-iron residual; the first sample is taken at ``t0_s``."""
    bias = (np.asarray(params.hard_iron_bias_frd_t)
            + params.hard_iron_initial_sigma_t * rng.standard_normal(3))
    return MagnetometerState(hard_iron_frd_t=frozen_array(bias), schedule=new_schedule(t0_s))


def step(state: MagnetometerState, truth: PayloadTruth, params: MagnetometerParams,
         rng: np.random.Generator) -> tuple[MagnetometerState, list[MagSample]]:
    """Advance the magnetometer to the loop step of ``truth``; return the samples delivered now."""
    t_s = float(truth.t_s)
    schedule = state.schedule
    if is_due(schedule, t_s, params.rate_hz):
        n = rng.standard_normal(3)
        keep = rng.random() >= params.dropout_probability
        schedule = mark_sampled(schedule, t_s, params.rate_hz)
        if keep:
            body = best().quat_to_dcm(np.asarray(truth.quat_frd_to_ned, float)).T @ np.asarray(
                params.earth_field_ned_t)
            measured = digitise(body + state.hard_iron_frd_t + params.noise_sigma_t * n,
                                params.quantisation_t, params.range_t)
            schedule = enqueue(schedule, t_s + params.latency_s,
                               MagSample(t_s=t_s, field_frd_t=frozen_array(measured)))
        state = MagnetometerState(state.hard_iron_frd_t, schedule)
    schedule, delivered = release(state.schedule, t_s, params.rate_hz)
    if schedule is not state.schedule:
        state = MagnetometerState(state.hard_iron_frd_t, schedule)
    return state, delivered
