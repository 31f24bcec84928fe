"""Barometer in the payload: static pressure and temperature.

Measurement model at each epoch t_k:

    pressure    = Q( P_atm(h_msl) + b + sigma_p n )       h_msl = ground_altitude_m - z_ned
    temperature = T_atm(h_msl) + sigma_T n

* P_atm, T_atm: the atmosphere passed to `step` (default: the ISA of
  ``airdrop_sim.environment``), at the payload's geometric MSL altitude; the drop
  zone's ground altitude is an argument of `step`, the same number the wind field
  and the rest of the scenario use (one source of truth);
* b: bias = fixed ``bias_pa`` + a turn-on part drawn N(0, initial sigma^2) + a slow
  random-walk drift K sqrt(dt) n between samples (thermal drift of the sensor, the
  day's pressure trend);
* Q: rounding to ``quantisation_pa``; the temperature is the static air temperature
  (the sensor is taken to be at air temperature) plus white noise.

Default figures: MS5611 / BMP388 class sensor at 25 Hz; 4 Pa noise (the sensor alone
gives ~1-2 Pa at high oversampling; the rest is the airflow over a descending
payload's static port, cf. the 4.3 Pa baro sigma of the Skyward NAS and the ~1 m
(~12 Pa) consumer figure in notes-gnc.md section 2); turn-on bias 20 Pa (~1.7 m) left
after setting it against the drop zone reference; drift 0.3 Pa/sqrt(s) (~10 Pa, under
1 m, over a 20-minute flight; NPS Snowflake saw enough drift to need a reference
uplink); 1 Pa resolution (MS5611's 0.01 mbar); 20 ms latency (the oversampled
conversions of pressure and temperature); temperature noise 0.1 K.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from airdrop_sim.environment import Atmosphere, isa
from airdrop_sim.model.kinematics import PayloadTruth
from airdrop_sim.params_io import validate

from ._common import Schedule, enqueue, is_due, mark_sampled, new_schedule, param, release

__all__ = ['BaroParams', 'BaroSample', 'BaroState', 'initial_state', 'step']


@dataclass(frozen=True)
class BaroParams:
    """Barometer error model; every field has a default (see the module docstring).

    Attributes:
        rate_hz: output rate [Hz].
        pressure_noise_sigma_pa: white noise per sample [Pa].
        bias_pa: fixed pressure offset [Pa].
        bias_initial_sigma_pa: random turn-on offset sigma [Pa].
        bias_drift_pa_per_rts: random-walk drift of the bias [Pa/sqrt(s)].
        quantisation_pa: output step [Pa] (0: none).
        temperature_noise_sigma_k: white noise on the temperature [K].
        latency_s: epoch to delivery [s].
        dropout_probability: chance that a sample is lost [-].
    """

    rate_hz: float = param(25.0, gt=0.0)
    pressure_noise_sigma_pa: float = param(4.0, ge=0.0)
    bias_pa: float = param(0.0)
    bias_initial_sigma_pa: float = param(20.0, ge=0.0)
    bias_drift_pa_per_rts: float = param(0.3, ge=0.0)
    quantisation_pa: float = param(1.0, ge=0.0)
    temperature_noise_sigma_k: float = param(0.1, ge=0.0)
    latency_s: float = param(0.02, ge=0.0)
    dropout_probability: float = param(0.0, ge=0.0, le=1.0)

    def __post_init__(self) -> None:
        validate(self)

    @classmethod
    def ideal(cls, rate_hz: float = 25.0) -> BaroParams:
        """No noise, bias, drift, quantisation, latency or dropouts."""
        return cls(rate_hz=rate_hz, pressure_noise_sigma_pa=0.0, bias_initial_sigma_pa=0.0,
                   bias_drift_pa_per_rts=0.0, quantisation_pa=0.0,
                   temperature_noise_sigma_k=0.0, latency_s=0.0)


@dataclass(frozen=True)
class BaroSample:
    """One barometer output, valid at ``t_s``.

    Attributes:
        t_s: epoch [s].
        pressure_pa: static pressure [Pa].
        temperature_k: temperature [K].
    """

    t_s: float
    pressure_pa: float
    temperature_k: float


@dataclass(frozen=True)
class BaroState:
    """Random part of the bias (turn-on + drift) [Pa] and the sample schedule."""

    bias_random_pa: float
    schedule: Schedule


def initial_state(params: BaroParams, rng: np.random.Generator, t0_s: float = 0.0) -> BaroState:
    """Draw the turn-on bias; the first sample is taken at ``t0_s``."""
    return BaroState(bias_random_pa=params.bias_initial_sigma_pa * float(rng.standard_normal()),
                     schedule=new_schedule(t0_s))


def step(state: BaroState, truth: PayloadTruth, params: BaroParams, rng: np.random.Generator,
         *, ground_altitude_m: float,
         atmosphere: Callable[[float], Atmosphere] = isa) -> tuple[BaroState, list[BaroSample]]:
    """Advance the barometer to the loop step of ``truth``; return the samples delivered now.

    Args:
        ground_altitude_m: MSL elevation of the drop-zone NED origin [m].
        atmosphere: geometric MSL altitude [m] -> `Atmosphere`; ISA by default.

    Raises:
        AtmosphereRangeError: the payload is outside the atmosphere model's range.
    """
    t_s = float(truth.t_s)
    schedule = state.schedule
    if is_due(schedule, t_s, params.rate_hz):
        n = rng.standard_normal(3)
        keep = rng.random() >= params.dropout_probability
        bias = state.bias_random_pa + params.bias_drift_pa_per_rts * math.sqrt(
            max(t_s - schedule.last_epoch_s, 0.0)) * float(n[0])
        air = atmosphere(float(ground_altitude_m) - float(truth.position_ned_m[2]))
        pressure = (air.pressure_pa + params.bias_pa + bias
                    + params.pressure_noise_sigma_pa * float(n[1]))
        if params.quantisation_pa > 0.0:
            pressure = round(pressure / params.quantisation_pa) * params.quantisation_pa
        temperature = air.temperature_k + params.temperature_noise_sigma_k * float(n[2])
        schedule = mark_sampled(schedule, t_s, params.rate_hz)
        if keep:
            sample = BaroSample(t_s=t_s, pressure_pa=pressure, temperature_k=temperature)
            schedule = enqueue(schedule, t_s + params.latency_s, sample)
        state = BaroState(bias_random_pa=bias, schedule=schedule)
    schedule, delivered = release(state.schedule, t_s, params.rate_hz)
    if schedule is not state.schedule:
        state = BaroState(state.bias_random_pa, schedule)
    return state, delivered
