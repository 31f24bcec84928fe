"""GNSS receiver: position and velocity of the payload in the drop-zone local NED frame.

Measurement model at each epoch t_k (the antenna is taken at the payload mass centre):

    position = p_ned + e_gm + sigma_white n      velocity = v_ned + sigma_vel n

* e_gm: first-order Gauss-Markov error per axis (satellite geometry, ionosphere and
  multipath change slowly), stationary sigma horizontal (north, east) and vertical
  (down), time constant ``position_correlation_time_s``; drawn from its stationary
  distribution at start and propagated exactly between samples;
* white position noise on top (receiver tracking noise), white velocity noise
  (Doppler velocity is nearly uncorrelated); all sigmas are per axis, 1-sigma;
* the sample's ``t_s`` is the measurement epoch (the time of validity); it is
  delivered ``latency_s`` later (receiver solution + serial link);
* an outage window (``outage_start_s``, ``outage_duration_s``; a zero duration, the
  default, disables it) makes the epochs inside it report ``fix=False`` with NaN
  position and velocity and infinite sigmas, as a receiver that keeps talking but has
  lost lock; a dropout (probability ``dropout_probability``) loses a message entirely.

Converting to WGS-84 is the job of a message adapter; this model stays in local NED.

Default figures (single-frequency receiver with SBAS, u-blox M8/M9 class, open sky;
recollection [M], consistent with the 2-3 m CEP and 0.05-0.1 m/s quoted in
notes-gnc.md section 2): 5 Hz; correlated error 1.5 m per horizontal axis (CEP ~1.8 m)
and 3.0 m vertical with a 100 s time constant; white 0.3 m / 0.5 m; velocity noise
0.05 m/s horizontal and 0.1 m/s vertical; latency 0.1 s; no dropouts, no outage.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airdrop_sim.model.kinematics import PayloadTruth
from airdrop_sim.params_io import validate

from ._common import (
    Schedule, enqueue, frozen_array, gauss_markov_step, is_due, mark_sampled, new_schedule,
    param, release)

__all__ = ['GnssParams', 'GnssSample', 'GnssState', 'initial_state', 'step']


@dataclass(frozen=True)
class GnssParams:
    """GNSS error model; every field has a default (see the module docstring).

    Attributes:
        rate_hz: solution rate [Hz].
        horizontal_position_correlated_sigma_m: Gauss-Markov sigma, north and east each [m].
        vertical_position_correlated_sigma_m: Gauss-Markov sigma, down [m].
        position_correlation_time_s: Gauss-Markov time constant [s].
        horizontal_position_white_sigma_m: white noise, north and east each [m].
        vertical_position_white_sigma_m: white noise, down [m].
        horizontal_velocity_sigma_mps: white noise, north and east each [m/s].
        vertical_velocity_sigma_mps: white noise, down [m/s].
        latency_s: epoch to delivery [s].
        dropout_probability: chance that a message is lost [-].
        outage_start_s: fault: start of a no-fix window [s].
        outage_duration_s: fault: its length [s]; 0 disables it.
    """

    rate_hz: float = param(5.0, gt=0.0)
    horizontal_position_correlated_sigma_m: float = param(1.5, ge=0.0)
    vertical_position_correlated_sigma_m: float = param(3.0, ge=0.0)
    position_correlation_time_s: float = param(100.0, gt=0.0)
    horizontal_position_white_sigma_m: float = param(0.3, ge=0.0)
    vertical_position_white_sigma_m: float = param(0.5, ge=0.0)
    horizontal_velocity_sigma_mps: float = param(0.05, ge=0.0)
    vertical_velocity_sigma_mps: float = param(0.1, ge=0.0)
    latency_s: float = param(0.1, ge=0.0)
    dropout_probability: float = param(0.0, ge=0.0, le=1.0)
    outage_start_s: float = param(0.0)
    outage_duration_s: float = param(0.0, ge=0.0)

    def __post_init__(self) -> None:
        validate(self)

    @classmethod
    def ideal(cls, rate_hz: float = 5.0) -> GnssParams:
        """No noise, correlated error, latency or dropouts."""
        return cls(rate_hz=rate_hz, horizontal_position_correlated_sigma_m=0.0,
                   vertical_position_correlated_sigma_m=0.0,
                   horizontal_position_white_sigma_m=0.0, vertical_position_white_sigma_m=0.0,
                   horizontal_velocity_sigma_mps=0.0, vertical_velocity_sigma_mps=0.0,
                   latency_s=0.0)

    @property
    def position_sigma_m(self) -> tuple[float, float]:
        """Total (horizontal per axis, vertical) position sigma [m] a receiver would report."""
        return (math.hypot(self.horizontal_position_correlated_sigma_m,
                           self.horizontal_position_white_sigma_m),
                math.hypot(self.vertical_position_correlated_sigma_m,
                           self.vertical_position_white_sigma_m))

    @property
    def velocity_sigma_mps(self) -> tuple[float, float]:
        """(horizontal per axis, vertical) velocity sigma [m/s]."""
        return (self.horizontal_velocity_sigma_mps, self.vertical_velocity_sigma_mps)

    def in_outage(self, t_s: float) -> bool:
        """True if an epoch at ``t_s`` falls in the outage window [start, start + duration)."""
        return (self.outage_duration_s > 0.0
                and self.outage_start_s <= t_s < self.outage_start_s + self.outage_duration_s)


@dataclass(frozen=True, eq=False)
class GnssSample:
    """One GNSS solution, valid at the epoch ``t_s`` (drop-zone local NED).

    Attributes:
        t_s: measurement epoch (time of validity) [s]; it arrives latency_s later.
        position_ned_m: position [m]; NaN without a fix.
        velocity_ned_mps: velocity [m/s]; NaN without a fix.
        position_sigma_m: reported 1-sigma (horizontal per axis, vertical) [m]; inf
            without a fix.
        velocity_sigma_mps: reported 1-sigma (horizontal per axis, vertical) [m/s].
        fix: True if the receiver has a 3-D fix.
    """

    t_s: float
    position_ned_m: np.ndarray
    velocity_ned_mps: np.ndarray
    position_sigma_m: tuple[float, float]
    velocity_sigma_mps: tuple[float, float]
    fix: bool


@dataclass(frozen=True, eq=False)
class GnssState:
    """Gauss-Markov position error (NED) and the sample schedule."""

    position_error_ned_m: np.ndarray
    schedule: Schedule


def _correlated_sigma(params: GnssParams) -> np.ndarray:
    h = params.horizontal_position_correlated_sigma_m
    return np.array([h, h, params.vertical_position_correlated_sigma_m])


def initial_state(params: GnssParams, rng: np.random.Generator, t0_s: float = 0.0) -> GnssState:
    """Draw the correlated error from its stationary distribution; first epoch at ``t0_s``."""
    return GnssState(
        position_error_ned_m=frozen_array(_correlated_sigma(params) * rng.standard_normal(3)),
        schedule=new_schedule(t0_s))


_NAN3 = frozen_array([math.nan] * 3)


def step(state: GnssState, truth: PayloadTruth, params: GnssParams,
         rng: np.random.Generator) -> tuple[GnssState, list[GnssSample]]:
    """Advance the receiver to the loop step of ``truth``; return the solutions delivered now."""
    t_s = float(truth.t_s)
    schedule = state.schedule
    if is_due(schedule, t_s, params.rate_hz):
        n = rng.standard_normal(9)
        keep = rng.random() >= params.dropout_probability
        error = gauss_markov_step(state.position_error_ned_m, _correlated_sigma(params),
                                  params.position_correlation_time_s,
                                  max(t_s - schedule.last_epoch_s, 0.0), n[0:3])
        schedule = mark_sampled(schedule, t_s, params.rate_hz)
        if keep:
            if params.in_outage(t_s):
                sample = GnssSample(t_s=t_s, position_ned_m=_NAN3, velocity_ned_mps=_NAN3,
                                    position_sigma_m=(math.inf, math.inf),
                                    velocity_sigma_mps=(math.inf, math.inf), fix=False)
            else:
                hp = params.horizontal_position_white_sigma_m
                hv = params.horizontal_velocity_sigma_mps
                position = (np.asarray(truth.position_ned_m, float) + error
                            + np.array([hp, hp, params.vertical_position_white_sigma_m]) * n[3:6])
                velocity = (np.asarray(truth.velocity_ned_mps, float)
                            + np.array([hv, hv, params.vertical_velocity_sigma_mps]) * n[6:9])
                sample = GnssSample(t_s=t_s, position_ned_m=frozen_array(position),
                                    velocity_ned_mps=frozen_array(velocity),
                                    position_sigma_m=params.position_sigma_m,
                                    velocity_sigma_mps=params.velocity_sigma_mps, fix=True)
            schedule = enqueue(schedule, t_s + params.latency_s, sample)
        state = GnssState(position_error_ned_m=frozen_array(error), schedule=schedule)
    schedule, delivered = release(state.schedule, t_s, params.rate_hz)
    if schedule is not state.schedule:
        state = GnssState(state.position_error_ned_m, schedule)
    return state, delivered
