"""Horizontal wind and airspeed from GNSS ground velocity and the estimated heading.

Model: the canopy flies at (nearly) zero sideslip and the payload's yaw follows it
through the riser spring, so the horizontal air-relative velocity points along the
heading psi:

    v_ground_ne = wind_ne + airspeed * (cos psi, sin psi) + noise

With psi given (not estimated), this is linear in x = (wind_n, wind_e, airspeed):
a three-state Kalman filter with random-walk process noise (``wind_init`` /
``wind_step``, the python-control contract ``step(state, inputs, params, dt)``).
``airspeed`` is the horizontal component of the air-relative velocity.

Only a change of heading separates wind from airspeed: in straight flight the
along-track combination is unobservable and its variance stays large.  The estimate
is ``converged`` once the heading has spanned ``converged_heading_span_rad`` since
the start *and* every direction of the covariance is below ``converged_sigma_mps``.

``fit_wind_circle`` is the batch alternative for loiter turns: ground-velocity
samples lie on a circle whose centre is the wind and whose radius is the airspeed
(no heading needed, so it also checks the magnetometer/heading chain).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import lru_cache

import numpy as np
from scipy.stats import chi2

from airdrop_sim.params_io import spec, validate

from .estimate import NavEstimate, WindEstimate
from .layout import E_ATT, E_VEL
from .rotations import wrap_angle_rad

__all__ = [
    'CircleFit',
    'WindInputs',
    'WindParams',
    'WindState',
    'fit_wind_circle',
    'wind_estimate_from_circle',
    'wind_init',
    'wind_inputs_from_nav',
    'wind_step',
]


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class WindParams:
    """Wind / airspeed filter parameters (1-sigma)."""

    wind_walk_mps_rts: float = _f(0.05, ge=0.0, doc='wind random walk [m/s/sqrt(s)]')
    airspeed_walk_mps_rts: float = _f(0.05, ge=0.0, doc='airspeed random walk')
    model_sigma_mps: float = _f(0.5, gt=0.0,
                                doc='sideslip, payload yaw swing, turbulence (per axis)')
    initial_wind_sigma_mps: float = _f(10.0, gt=0.0)
    initial_airspeed_mps: float = _f(12.0, ge=0.0)
    initial_airspeed_sigma_mps: float = _f(6.0, gt=0.0)
    update_interval_s: float = _f(0.2, ge=0.0,
                                  doc='fuse at most this often (inputs are time-correlated)')
    heading_error_correlation_s: float = _f(
        5.0, ge=0.0, doc='heading errors are slow: their cross-track noise is inflated '
                         'by this time / update_interval_s')
    max_heading_sigma_rad: float = _f(0.1, gt=0.0,
                                      doc='no update while the heading is this uncertain')
    gate_probability: float = _f(0.9999, gt=0.5, lt=1.0)
    reopen_after_rejections: int = _f(
        25, ge=1, doc='this many gated samples in a row mean the wind moved faster than '
                      'the random walk allows (a gust, shear): the wind covariance is '
                      'reopened just enough for the sample to pass the gate, and fused')
    converged_heading_span_rad: float = _f(math.pi, gt=0.0, le=4.0 * math.pi)
    converged_sigma_mps: float = _f(0.5, gt=0.0)

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True, eq=False)
class WindInputs:
    """One ground-velocity sample and the heading at the same time."""

    ground_velocity_ned_mps: np.ndarray    # (2,) or (3,); only north, east used
    heading_rad: float                     # payload heading, clockwise from north
    ground_velocity_sigma_mps: float = 0.0
    heading_sigma_rad: float = 0.0


@dataclass(frozen=True, eq=False)
class WindState:
    """Filter state; ``heading_*`` track the unwrapped heading for observability."""

    t_s: float
    x: np.ndarray                 # (wind_n [m/s], wind_e [m/s], airspeed [m/s])
    P: np.ndarray                 # 3 x 3
    since_update_s: float = math.inf
    heading_last_rad: float | None = None
    heading_unwrapped_rad: float = 0.0
    heading_min_rad: float = 0.0
    heading_max_rad: float = 0.0
    n_fused: int = 0
    n_gated: int = 0
    gated_run: int = 0            # gated samples in a row
    n_reopened: int = 0           # covariance reopened after a run of gated samples
    n_invalid: int = 0
    n_skipped: int = 0            # heading too uncertain

    @property
    def heading_span_rad(self) -> float:
        return self.heading_max_rad - self.heading_min_rad


@lru_cache(maxsize=8)
def _gate(probability: float) -> float:
    return float(chi2.ppf(probability, 2))


def wind_init(params: WindParams, t_s: float = 0.0, *,
              initial: 'CircleFit | None' = None) -> WindState:
    """Start from the prior (no wind, ``initial_airspeed_mps``) or from a circle fit."""
    if initial is not None and initial.ok:
        x = np.array([initial.wind_ned_mps[0], initial.wind_ned_mps[1],
                      initial.airspeed_mps])
        P = initial.covariance + np.eye(3) * 0.01
        span = initial.heading_span_rad
    else:
        x = np.array([0.0, 0.0, params.initial_airspeed_mps])
        P = np.diag([params.initial_wind_sigma_mps ** 2] * 2
                    + [params.initial_airspeed_sigma_mps ** 2])
        span = 0.0
    return WindState(t_s=float(t_s), x=x, P=P, heading_max_rad=span)


def _estimate(state: WindState, params: WindParams) -> WindEstimate:
    sigma_max = math.sqrt(max(0.0, float(np.linalg.eigvalsh(state.P)[-1])))
    converged = (state.heading_span_rad >= params.converged_heading_span_rad
                 and sigma_max <= params.converged_sigma_mps)
    return WindEstimate(t_s=state.t_s,
                        wind_ned_mps=np.array([state.x[0], state.x[1], 0.0]),
                        airspeed_mps=float(state.x[2]),
                        covariance=state.P.copy(),
                        converged=bool(converged))


def wind_step(state: WindState, inputs: WindInputs, params: WindParams,
              dt_s: float) -> tuple[WindState, WindEstimate]:
    """Advance by ``dt_s`` [s] and fuse ``inputs`` (taken at the new time).

    Invalid inputs (NaN / inf) only advance time (counted ``n_invalid``); a sample
    failing the chi-square gate is counted ``n_gated``.  After
    ``reopen_after_rejections`` gated samples in a row the filter has locked itself
    out (its covariance too small for a wind that moved): the wind block of ``P``
    grows by the least variance that lets the sample through the gate and the sample
    is fused (counted ``n_reopened``) instead of the estimate staying frozen.

    Raises:
        ValueError: ``dt_s`` negative or not finite.
    """
    if not (math.isfinite(dt_s) and dt_s >= 0.0):
        raise ValueError(f'dt_s must be finite and >= 0, got {dt_s!r}')
    q = np.array([params.wind_walk_mps_rts ** 2] * 2 + [params.airspeed_walk_mps_rts ** 2])
    P = state.P + np.diag(q * dt_s)
    x = state.x
    new = replace(state, t_s=state.t_s + dt_s, P=P,
                  since_update_s=state.since_update_s + dt_s)

    vg = np.asarray(inputs.ground_velocity_ned_mps, dtype=float).reshape(-1)[:2]
    psi = float(inputs.heading_rad)
    extra = (float(inputs.ground_velocity_sigma_mps), float(inputs.heading_sigma_rad))
    if vg.shape != (2,) or not (np.all(np.isfinite(vg)) and math.isfinite(psi)
                                and all(math.isfinite(e) for e in extra)):
        new = replace(new, n_invalid=state.n_invalid + 1)
        return new, _estimate(new, params)

    # Heading span (unwrapped, since the start).
    if state.heading_last_rad is None:
        unwrapped = state.heading_unwrapped_rad
        h_min, h_max = state.heading_min_rad, state.heading_max_rad
    else:
        unwrapped = state.heading_unwrapped_rad + wrap_angle_rad(psi - state.heading_last_rad)
        h_min = min(state.heading_min_rad, unwrapped)
        h_max = max(state.heading_max_rad, unwrapped)
    new = replace(new, heading_last_rad=psi, heading_unwrapped_rad=unwrapped,
                  heading_min_rad=h_min, heading_max_rad=h_max)

    if new.since_update_s + 1e-9 < params.update_interval_s:
        return new, _estimate(new, params)
    if extra[1] > params.max_heading_sigma_rad:
        new = replace(new, n_skipped=state.n_skipped + 1, since_update_s=0.0)
        return new, _estimate(new, params)

    c, s = math.cos(psi), math.sin(psi)
    H = np.array([[1.0, 0.0, c], [0.0, 1.0, s]])
    y = vg - H @ x
    # A heading error moves the air velocity sideways; it is correlated over
    # heading_error_correlation_s, so each update carries only a share of it.
    n = np.array([-s, c])
    n_corr = max(1.0, params.heading_error_correlation_s / max(params.update_interval_s, 1e-3))
    R = (np.eye(2) * (params.model_sigma_mps ** 2 + extra[0] ** 2)
         + np.outer(n, n) * n_corr * (max(x[2], 0.0) * extra[1]) ** 2)
    S = H @ P @ H.T + R
    S_inv = np.linalg.inv(S)
    reopened = 0
    if float(y @ S_inv @ y) > _gate(params.gate_probability):
        if state.gated_run + 1 < params.reopen_after_rejections:
            new = replace(new, n_gated=state.n_gated + 1, gated_run=state.gated_run + 1,
                          since_update_s=0.0)
            return new, _estimate(new, params)
        # the least reopening that lets this sample through the gate: a wind-block
        # variance c with y' (S + c I)^-1 y <= gate, so one sample moves the estimate
        # part of the way, not all of it
        gate = _gate(params.gate_probability)
        c = max(0.0, float(y @ y) / gate - float(np.linalg.eigvalsh(S)[0]))
        P = P.copy()
        P[:2, :2] += np.eye(2) * c
        S = H @ P @ H.T + R
        S_inv = np.linalg.inv(S)
        reopened = 1
    K = P @ H.T @ S_inv
    IKH = np.eye(3) - K @ H
    P = IKH @ P @ IKH.T + K @ R @ K.T
    new = replace(new, x=x + K @ y, P=0.5 * (P + P.T), since_update_s=0.0,
                  n_fused=state.n_fused + 1, gated_run=0,
                  n_reopened=state.n_reopened + reopened)
    return new, _estimate(new, params)


def wind_inputs_from_nav(nav: NavEstimate) -> WindInputs:
    """Ground velocity and heading from the navigation estimate, with their sigmas."""
    cov = nav.covariance
    return WindInputs(
        ground_velocity_ned_mps=np.asarray(nav.velocity_ned_mps, dtype=float)[:2],
        heading_rad=float(nav.heading_rad),
        ground_velocity_sigma_mps=math.sqrt(max(0.0, 0.5 * (
            cov[E_VEL.start, E_VEL.start] + cov[E_VEL.start + 1, E_VEL.start + 1]))),
        heading_sigma_rad=math.sqrt(max(0.0, cov[E_ATT.stop - 1, E_ATT.stop - 1])),
    )


# ------------------------------------------------------------------------ circle fit

@dataclass(frozen=True, eq=False)
class CircleFit:
    """Least-squares circle through ground-velocity samples: centre = wind."""

    wind_ned_mps: np.ndarray       # (3,), z = 0
    airspeed_mps: float            # radius
    rms_residual_mps: float
    heading_span_rad: float        # angular coverage of the samples around the centre
    n_samples: int
    covariance: np.ndarray         # 3 x 3 over (wind_n, wind_e, airspeed)
    ok: bool


def _coverage_rad(angles: np.ndarray) -> float:
    a = np.sort(np.mod(angles, 2.0 * math.pi))
    gaps = np.diff(np.concatenate([a, a[:1] + 2.0 * math.pi]))
    return float(2.0 * math.pi - gaps.max())


def fit_wind_circle(ground_velocity_ne_mps, *, min_heading_span_rad: float = math.pi,
                    max_rms_residual_mps: float = 1.5, iterations: int = 10) -> CircleFit:
    """Fit a circle to horizontal ground velocities [m/s], shape (N, 2) or (N, 3).

    Algebraic (Kasa) fit, refined by Gauss-Newton on the geometric residuals
    |v_i - c| - r.  ``ok`` needs N >= 4 finite samples, coverage of at least
    ``min_heading_span_rad`` around the centre and an RMS residual below
    ``max_rms_residual_mps``.  The covariance is s^2 (J^T J)^-1.
    """
    v = np.asarray(ground_velocity_ne_mps, dtype=float)
    v = v.reshape(len(v), -1)[:, :2] if v.size else np.zeros((0, 2))
    v = v[np.all(np.isfinite(v), axis=1)]
    n = len(v)
    bad = CircleFit(np.full(3, math.nan), math.nan, math.nan, 0.0, n,
                    np.full((3, 3), math.nan), False)
    if n < 4:
        return bad
    A = np.column_stack([2.0 * v, np.ones(n)])
    b = np.sum(v * v, axis=1)
    sol, *_ = np.linalg.lstsq(A, b, rcond=None)
    centre = sol[:2]
    radius = math.sqrt(max(sol[2] + float(centre @ centre), 0.0))
    J = np.zeros((n, 3))
    for _ in range(iterations):
        d = v - centre
        dist = np.linalg.norm(d, axis=1)
        if np.any(dist < 1e-9):
            return bad
        r = dist - radius
        J[:, :2] = -d / dist[:, None]
        J[:, 2] = -1.0
        step, *_ = np.linalg.lstsq(J, -r, rcond=None)
        centre = centre + step[:2]
        radius += float(step[2])
        if float(step @ step) < 1e-16:
            break
    d = v - centre
    dist = np.linalg.norm(d, axis=1)
    r = dist - radius
    J[:, :2] = -d / dist[:, None]
    J[:, 2] = -1.0
    rms = float(math.sqrt(np.mean(r * r)))
    dof = max(n - 3, 1)
    try:
        cov = float(r @ r) / dof * np.linalg.inv(J.T @ J)
    except np.linalg.LinAlgError:
        return bad
    span = _coverage_rad(np.arctan2(d[:, 1], d[:, 0]))
    ok = bool(radius > 0.0 and span >= min_heading_span_rad and rms <= max_rms_residual_mps
              and np.all(np.isfinite(cov)))
    return CircleFit(np.array([centre[0], centre[1], 0.0]), float(radius), rms, span, n,
                     0.5 * (cov + cov.T), ok)


def wind_estimate_from_circle(fit: CircleFit, t_s: float) -> WindEstimate:
    """A circle fit as a ``WindEstimate`` (``converged`` = the fit is ``ok``)."""
    return WindEstimate(t_s=float(t_s), wind_ned_mps=fit.wind_ned_mps.copy(),
                        airspeed_mps=fit.airspeed_mps, covariance=fit.covariance.copy(),
                        converged=fit.ok)
