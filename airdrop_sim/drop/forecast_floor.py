"""What no forecast of the turbulence takes back: the spread of a drop's drift over its
last T seconds left after the best forecast made T seconds out from a given knowledge.

`floor.uncorrected_miss_ne_m` measures the drift a drop met against one forecast (the
wind low-passed over 5 s).  This module asks what a better forecast could do.  The
Dryden field (`environment.turbulence_field`) is a linear filter of white noise, so the
wind along a known descent h(t) is Gaussian, and the drift over the last T s splits into
what the knowledge at T s out predicts and a remainder no forecast from that knowledge
removes.  The remainder's distribution is drawn here by Monte Carlo, for three
knowledges of the turbulence at T s out, each exact (no sensor noise):

* ``'nothing'``: only its statistics (the mean wind is known and cancels);
* ``'payload_wind'``: the turbulence (u, v, w) at the payload, with the best linear
  forecast from it (fitted on the draws);
* ``'field_state'``: the state of every forming filter at every height, the most a
  forecast could know; what remains is the response to the noise after that instant.

The horizontal drift is the integral of (u, v) along the descent; a vertical gust moves
the landing through the flight time, by the ground velocity times
-integral(w) / sink.  The result is the (along, across) miss [m] in mean-wind axes (u
along the air's motion, v to its right) that a drop aimed perfectly T s out and never
corrected after would keep: a median under it at T needs corrections after T s out.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import lfilter

from airdrop_sim.environment.dryden import (
    DRYDEN_HEIGHT_MAX_M, DRYDEN_HEIGHT_MIN_M, FT_M, DrydenTurbulence, w20_mps)
from airdrop_sim.environment.dryden_filters import FormingFilter
from airdrop_sim.environment.turbulence_field import (
    TURBULENCE_HEIGHTS_M, forming_filters, interval_covariances, joint_state_covariance)

__all__ = ['KNOWLEDGES', 'drop_forecast_floor', 'forecast_residual_wind_axes_m']

KNOWLEDGES = ('nothing', 'payload_wind', 'field_state')

_LOG_H0 = math.log(DRYDEN_HEIGHT_MIN_M)
_INV_DLOG = (len(TURBULENCE_HEIGHTS_M) - 1) / math.log(DRYDEN_HEIGHT_MAX_M / DRYDEN_HEIGHT_MIN_M)


def _unit_records(filters: list[FormingFilter], joint: np.ndarray, n_steps: int,
                  n_draws: int, stationary: bool, rng: np.random.Generator) -> np.ndarray:
    """(n_draws, n_steps, n_heights) unit-variance outputs of one component: from the
    stationary joint state (``stationary``) or from zero (the forced response alone)."""
    order = filters[0].order
    noise = rng.standard_normal((n_draws, n_steps, order))
    out = np.empty((n_draws, n_steps, len(filters)))
    if stationary:
        evals, evecs = np.linalg.eigh(joint)
        x0 = rng.standard_normal((n_draws, joint.shape[0])) @ (
            evecs * np.sqrt(np.clip(evals, 0.0, None))).T
    for i, f in enumerate(filters):
        nums, den = f.transfer_coefficients()
        y = sum(lfilter(num, den, noise[:, :, ch], axis=1) for ch, num in enumerate(nums))
        if stationary:
            k_tau = f.tau * np.arange(n_steps)
            xi = x0[:, i * order:(i + 1) * order]
            free = (xi @ f.c)[:, None]
            if order > 1:
                free = free + k_tau[None, :] * (xi @ (f.c @ f.nilpotent))[:, None]
            y = y + free * np.exp(-k_tau)[None, :]
        out[:, :, i] = y
    return out


def _along_path(records: np.ndarray, filters: list[FormingFilter], joint: np.ndarray,
                heights_m: np.ndarray) -> np.ndarray:
    """(n_draws, n_steps) unit values at the path's heights (one per step), interpolated
    in ln(h) and renormalised to unit stationary variance as the field does."""
    y = (np.log(heights_m) - _LOG_H0) * _INV_DLOG
    j = np.minimum(y.astype(np.intp), len(filters) - 2)
    f = y - j
    a = 1.0 - f
    cross = interval_covariances(filters, joint)[:, 2]      # Cov(A, C): the two heights
    var = a * a + f * f + 2.0 * a * f * cross[j]
    k = np.arange(len(heights_m))
    return (a * records[:, k, j] + f * records[:, k, j + 1]) / np.sqrt(var)


def forecast_residual_wind_axes_m(heights_agl_m, turbulence: DrydenTurbulence,
                                  knowledge: str, ground_velocity_uv_mps=(0.0, 0.0),
                                  sink_mps: float = 1.0, n_draws: int = 1000,
                                  rng: np.random.Generator | None = None) -> np.ndarray:
    """(n_draws, 2) draws of the (along, across) miss [m], mean-wind axes, that remains
    after the best forecast from ``knowledge`` (one of `KNOWLEDGES`) made at the first
    sample of a descent.

    Args:
        heights_agl_m: the payload's height AGL [m] at each step of
            ``turbulence.sample_period_s`` from T s out to touchdown (T = steps x period).
        turbulence: the Dryden settings of the field (level, nominal airspeed, period).
        ground_velocity_uv_mps: the ground velocity (along, across the mean wind) [m/s]
            that a change of flight time carries the landing by.
        sink_mps: the mean descent rate [m/s] that turns integral(w) into flight time.
        n_draws: Monte Carlo draws (>= 20 for the fitted forecast of 'payload_wind').
    """
    if knowledge not in KNOWLEDGES:
        raise ValueError(f'knowledge must be one of {KNOWLEDGES}, got {knowledge!r}')
    h = np.asarray(heights_agl_m, dtype=float).reshape(-1)
    if h.size < 2 or not np.all(np.isfinite(h)):
        raise ValueError('heights_agl_m needs at least two finite heights')
    vg = np.asarray(ground_velocity_uv_mps, dtype=float).reshape(-1)
    if vg.shape != (2,) or not np.all(np.isfinite(vg)):
        raise ValueError(f'ground_velocity_uv_mps must be two finite numbers, got {vg!r}')
    if not (math.isfinite(sink_mps) and sink_mps > 0.0):
        raise ValueError(f'sink_mps must be finite and > 0, got {sink_mps!r}')
    if int(n_draws) < 20:
        raise ValueError(f'n_draws must be >= 20, got {n_draws!r}')
    if turbulence.level == 'none':
        return np.zeros((int(n_draws), 2))
    rng = np.random.default_rng() if rng is None else rng
    hc = np.clip(h, DRYDEN_HEIGHT_MIN_M, DRYDEN_HEIGHT_MAX_M)
    sigma_w = 0.1 * w20_mps(turbulence.level)
    sigma = (sigma_w / (0.177 + 0.000823 * hc / FT_M) ** 0.4,) * 2 + (np.full_like(hc, sigma_w),)
    dt = turbulence.sample_period_s
    stationary = knowledge != 'field_state'
    paths = []
    for filters, sig in zip(forming_filters(turbulence), sigma):
        joint = joint_state_covariance(filters)
        rec = _unit_records(filters, joint, h.size, int(n_draws), stationary, rng)
        paths.append(_along_path(rec, filters, joint, hc) * sig)
    u, v, w = paths
    flight = -(w.sum(axis=1) * dt) / sink_mps          # a downdraft lands earlier
    miss = np.stack([u.sum(axis=1) * dt + vg[0] * flight,
                     v.sum(axis=1) * dt + vg[1] * flight], axis=1)
    if knowledge == 'payload_wind':
        known = np.stack([u[:, 0], v[:, 0], w[:, 0], np.ones(len(u))], axis=1)
        beta, *_ = np.linalg.lstsq(known, miss, rcond=None)
        miss = miss - known @ beta
    return miss


def drop_forecast_floor(record: dict, turbulence: DrydenTurbulence, wind_from_deg: float,
                        horizons_s, n_draws: int, rng: np.random.Generator
                        ) -> dict[str, dict[float, np.ndarray]]:
    """For a flown drop (``DropRecord.arrays()``: ``t_s``, ``truth_position_ned_m``,
    ``truth_velocity_ned_mps``): per knowledge and horizon T [s], ``n_draws`` radial
    misses [m] left by the best forecast made T s before its touchdown, on its own
    descent, mean ground velocity and sink rate over those T s.  ``wind_from_deg``: the
    mean wind's direction (from, clockwise from north), which sets the mean-wind axes.
    Horizons longer than the drop are left out."""
    t = np.asarray(record['t_s'], dtype=float)
    pos = np.asarray(record['truth_position_ned_m'], dtype=float)
    vel = np.asarray(record['truth_velocity_ned_mps'], dtype=float)
    if len(t) < 2 or not (len(pos) == len(vel) == len(t)):
        raise ValueError('the record needs at least two samples of t_s, truth position '
                         'and truth velocity, all of the same length')
    to = math.radians(wind_from_deg + 180.0)
    u_ne = np.array([math.cos(to), math.sin(to)])
    v_ne = np.array([-math.sin(to), math.cos(to)])
    out: dict[str, dict[float, np.ndarray]] = {k: {} for k in KNOWLEDGES}
    for horizon in horizons_s:
        if horizon <= 0.0 or horizon > t[-1] - t[0]:
            continue
        grid = np.arange(t[-1] - horizon, t[-1], turbulence.sample_period_s)
        heights = np.maximum(np.interp(grid, t, pos[-1, 2] - pos[:, 2]), 0.0)
        last = t >= t[-1] - horizon
        vg_ne = vel[last, :2].mean(axis=0)
        sink = max(float(pos[-1, 2] - pos[last, 2][0]) / horizon, 0.1)
        for knowledge in KNOWLEDGES:
            miss = forecast_residual_wind_axes_m(
                heights, turbulence, knowledge,
                ground_velocity_uv_mps=(float(vg_ne @ u_ne), float(vg_ne @ v_ne)),
                sink_mps=sink, n_draws=n_draws, rng=rng)
            out[knowledge][float(horizon)] = np.hypot(miss[:, 0], miss[:, 1])
    return out
