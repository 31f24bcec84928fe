"""Dryden turbulence as a precomputed, immutable function of (time, height AGL).

How the field is built (once, by `make_turbulence_field`):

1. Eight reference heights, log-spaced from 10 ft to 1000 ft AGL
   (3.05 ... 304.8 m, ratio ~1.93).
2. At each height and for each component (u, v, w) the MIL-F-8785C scale
   length gives a time constant T = L / V with V the vehicle's *nominal
   airspeed* (`DrydenTurbulence.airspeed_mps`). Taylor's frozen-field
   hypothesis with the ground speed is poor for a slow parafoil whose
   airspeed is comparable with the turbulence and the wind, so the field is
   generated in time along the vehicle's path through the air instead.
3. One white-noise sequence per component (two for the second-order v and w
   filters), drawn from ``Generator(PCG64(child of SeedSequence(seed)))``,
   drives the filters of ALL heights, so the field is coherent in height.
   The filters are sampled exactly (`dryden_filters`), and the filter states
   start from their joint stationary distribution, so the record is
   statistically stationary from t = 0 (no warm-up transient).
4. The records are stored with unit variance; the intensity sigma(h) is
   applied at query time with the exact MIL-F-8785C formula at the query
   height.

At query time the unit-variance records are interpolated bilinearly: linearly
in time between samples and linearly in ln(h) between reference heights.
Plain interpolation of partly correlated samples would lower the variance
between nodes (sigma_w by ~6 % at 10 ft with V = 10 m/s and dt = 0.05 s,
by ~25 % if dt exceeds L_w / V); the
interpolated value is therefore divided by its exact standard deviation,
computed from the known auto- and cross-covariances of the four corner
samples, so the intensity is exact at every (t, h). What remains approximate
is the correlation structure between nodes (a blend of the neighbours'
correlation times).

The field does not depend on horizontal position (canopy and payload see
the same turbulence up to their height difference). Heights are clamped to
[10 ft, 1000 ft] (see `dryden`). Times outside [0, duration_s] raise
ValueError; nothing wraps around.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .dryden import (
    DRYDEN_HEIGHT_MAX_M, DRYDEN_HEIGHT_MIN_M, FT_M, DrydenTurbulence, dryden_scales, w20_mps)
from .dryden_filters import (
    FormingFilter, lateral_filter, longitudinal_filter, stationary_cross_covariance)

__all__ = ['TURBULENCE_HEIGHTS_M', 'TurbulenceField', 'forming_filters',
           'interval_covariances', 'joint_state_covariance', 'make_turbulence_field']

_N_HEIGHTS = 8
TURBULENCE_HEIGHTS_M: tuple[float, ...] = tuple(
    float(h) for h in np.geomspace(DRYDEN_HEIGHT_MIN_M, DRYDEN_HEIGHT_MAX_M, _N_HEIGHTS))
_LOG_H0 = math.log(DRYDEN_HEIGHT_MIN_M)
_INV_DLOG = (_N_HEIGHTS - 1) / math.log(DRYDEN_HEIGHT_MAX_M / DRYDEN_HEIGHT_MIN_M)
_INV_FT = 1.0 / FT_M


def _time_error(t_s: float, duration_s: float) -> ValueError:
    return ValueError(
        f't_s={t_s!r} is outside the turbulence record [0, {duration_s!r}] s; '
        f'build the wind with a longer DrydenTurbulence.duration_s')


@dataclass(frozen=True, eq=False)
class TurbulenceField:
    """Immutable Dryden turbulence record; velocities in mean-wind axes.

    Axes: u along the mean wind (the direction the air moves), v to its right
    (90 deg clockwise seen from above), w down. Build with
    `make_turbulence_field`; the arrays are read-only.

    Attributes:
        params: the settings it was built from.
        seed: the random seed it was built from.
        sigma_w_mps: vertical intensity 0.1 W20 [m/s] (height independent).
        unit_uvw: unit-variance records, shape (n_samples, n_heights, 3), on the
            time grid k * sample_period_s and the heights TURBULENCE_HEIGHTS_M.
        interval_cov: shape (n_heights - 1, 15): for each height interval j and
            component c (u, v, w), five covariances of the corners of an
            interpolation cell (see `interval_covariances`) that keep the
            interpolated variance exactly 1.
    """

    params: DrydenTurbulence
    seed: int
    sigma_w_mps: float
    unit_uvw: np.ndarray
    interval_cov: np.ndarray
    _interval_cov_rows: tuple[tuple[float, ...], ...] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        # Plain-float copy for the scalar path (faster than indexing an array).
        object.__setattr__(self, '_interval_cov_rows',
                           tuple(tuple(float(x) for x in row) for row in self.interval_cov))

    @property
    def duration_s(self) -> float:
        return self.params.duration_s

    def velocity_uvw_mps(self, t_s: float, height_agl_m: float) -> tuple[float, float, float]:
        """Turbulence (u, v, w) [m/s] in mean-wind axes at time [s] and height AGL [m].

        Raises:
            ValueError: t_s outside [0, duration_s] or NaN; height NaN.
        """
        x = t_s / self.params.sample_period_s
        n_last = self.unit_uvw.shape[0] - 2
        if not 0.0 <= t_s <= self.params.duration_s:
            raise _time_error(t_s, self.params.duration_s)
        k = int(x)
        if k > n_last:
            k = n_last
        b = x - k
        p = 1.0 - b
        h = height_agl_m
        if h != h:
            raise ValueError('height_agl_m is NaN')
        if h < DRYDEN_HEIGHT_MIN_M:
            h = DRYDEN_HEIGHT_MIN_M
        elif h > DRYDEN_HEIGHT_MAX_M:
            h = DRYDEN_HEIGHT_MAX_M
        y = (math.log(h) - _LOG_H0) * _INV_DLOG
        j = int(y)
        if j > _N_HEIGHTS - 2:
            j = _N_HEIGHTS - 2
        f = y - j
        a = 1.0 - f
        (ca, cc), (cb, cd) = self.unit_uvw[k:k + 2, j:j + 2].tolist()
        wa, wb, wc, wd = p * a, b * a, p * f, b * f
        s2 = wa * wa + wb * wb + wc * wc + wd * wd
        e_ab, e_cd, e_same, e_ad, e_bc = (
            2.0 * wa * wb, 2.0 * wc * wd, 2.0 * (wa * wc + wb * wd), 2.0 * wa * wd, 2.0 * wb * wc)
        q = self._interval_cov_rows[j]
        out = [0.0, 0.0, 0.0]
        for i in range(3):
            r_lo, r_hi, c0, c_ad, c_bc = q[5 * i:5 * i + 5]
            var = s2 + e_ab * r_lo + e_cd * r_hi + e_same * c0 + e_ad * c_ad + e_bc * c_bc
            out[i] = (wa * ca[i] + wb * cb[i] + wc * cc[i] + wd * cd[i]) / math.sqrt(var)
        sigma_w = self.sigma_w_mps
        sigma_uv = sigma_w / (0.177 + 0.000823 * h * _INV_FT) ** 0.4
        return sigma_uv * out[0], sigma_uv * out[1], sigma_w * out[2]

    def velocity_uvw_many_mps(self, t_s: float, heights_agl_m: np.ndarray) -> np.ndarray:
        """Vectorised `velocity_uvw_mps` for one time and many heights; shape (N, 3) [m/s]."""
        if not 0.0 <= t_s <= self.params.duration_s:
            raise _time_error(t_s, self.params.duration_s)
        h = np.asarray(heights_agl_m, dtype=float).reshape(-1)
        if np.isnan(h).any():
            raise ValueError('heights_agl_m contains NaN')
        x = t_s / self.params.sample_period_s
        k = min(int(x), self.unit_uvw.shape[0] - 2)
        b = x - k
        p = 1.0 - b
        h = np.clip(h, DRYDEN_HEIGHT_MIN_M, DRYDEN_HEIGHT_MAX_M)
        y = (np.log(h) - _LOG_H0) * _INV_DLOG
        j = np.minimum(y.astype(np.intp), _N_HEIGHTS - 2)
        f = (y - j)[:, None]
        a = 1.0 - f
        rec = self.unit_uvw
        ca, cb, cc, cd = rec[k, j], rec[k + 1, j], rec[k, j + 1], rec[k + 1, j + 1]
        q = self.interval_cov[j].reshape(-1, 3, 5)
        wa, wb, wc, wd = p * a, b * a, p * f, b * f
        var = (wa * wa + wb * wb + wc * wc + wd * wd
               + 2.0 * (wa * wb * q[..., 0] + wc * wd * q[..., 1] + (wa * wc + wb * wd) * q[..., 2]
                        + wa * wd * q[..., 3] + wb * wc * q[..., 4]))
        unit = (wa * ca + wb * cb + wc * cc + wd * cd) / np.sqrt(var)
        sigma_w = self.sigma_w_mps
        sigma_uv = sigma_w / (0.177 + 0.000823 * h * _INV_FT) ** 0.4
        return unit * np.stack([sigma_uv, sigma_uv, np.full_like(h, sigma_w)], axis=1)


def joint_state_covariance(filters: list[FormingFilter]) -> np.ndarray:
    """Stationary covariance of the stacked states of ``filters`` (one per reference
    height) driven by one shared noise sequence, shape (n_heights * order,) * 2."""
    order = filters[0].order
    m = len(filters)
    joint = np.zeros((m * order, m * order))
    for i, fi in enumerate(filters):
        for j in range(i, m):
            block = stationary_cross_covariance(fi, filters[j])
            joint[i * order:(i + 1) * order, j * order:(j + 1) * order] = block
            joint[j * order:(j + 1) * order, i * order:(i + 1) * order] = block.T
    return joint


def forming_filters(params: DrydenTurbulence) -> tuple[list[FormingFilter], ...]:
    """The u, v and w forming filters of every reference height, time scaled by
    L / ``params.airspeed_mps`` and sampled at ``params.sample_period_s``."""
    dt = params.sample_period_s
    v = params.airspeed_mps
    scales = [dryden_scales(params.level, h) for h in TURBULENCE_HEIGHTS_M]
    return ([longitudinal_filter(dt * v / s.length_u_m) for s in scales],
            [lateral_filter(dt * v / s.length_v_m) for s in scales],
            [lateral_filter(dt * v / s.length_w_m) for s in scales])


def _component_records(filters: list[FormingFilter], rng: np.random.Generator,
                       n_samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Unit-variance records (n_samples, n_heights) of one component, and the
    joint stationary state covariance of all its filters (shared noise)."""
    order = filters[0].order
    m = len(filters)
    joint = joint_state_covariance(filters)
    # Initial states from the joint stationary distribution: x0 = S z, S S^T = joint.
    evals, evecs = np.linalg.eigh(joint)
    root = evecs * np.sqrt(np.clip(evals, 0.0, None))
    x0 = root @ rng.standard_normal(m * order)
    # Drawn as (n_samples, order) so a longer record keeps the same prefix.
    noise = rng.standard_normal((n_samples, order))
    out = np.empty((n_samples, m))
    for i, fi in enumerate(filters):
        out[:, i] = (fi.forced_response(noise)
                     + fi.free_response(x0[i * order:(i + 1) * order], n_samples))
    return out, joint


def interval_covariances(filters: list[FormingFilter], joint: np.ndarray) -> np.ndarray:
    """(n_heights - 1, 5) covariances of the four corners of each interpolation cell.

    Corners: A = (k, j), B = (k+1, j), C = (k, j+1), D = (k+1, j+1). Columns:
    Cov(A,B), Cov(C,D), Cov(A,C) = Cov(B,D), Cov(A,D), Cov(B,C).
    """
    order = filters[0].order
    rows = []
    for j in range(len(filters) - 1):
        lo, hi = filters[j], filters[j + 1]
        x_lohi = joint[j * order:(j + 1) * order, (j + 1) * order:(j + 2) * order]
        rows.append([
            lo.c @ lo.phi @ lo.p @ lo.c,
            hi.c @ hi.phi @ hi.p @ hi.c,
            lo.c @ x_lohi @ hi.c,
            lo.c @ x_lohi @ hi.phi.T @ hi.c,
            lo.c @ lo.phi @ x_lohi @ hi.c,
        ])
    return np.array(rows)


def make_turbulence_field(params: DrydenTurbulence, seed: int) -> TurbulenceField | None:
    """Build the turbulence record for `params`; None when the level is 'none'.

    Args:
        params: Dryden settings (level, nominal airspeed, duration, step).
        seed: non-negative integer; equal seeds and params give identical fields.
    """
    if params.level == 'none':
        return None
    n_samples = max(2, math.ceil(params.duration_s / params.sample_period_s - 1e-9) + 1)
    streams = np.random.SeedSequence(seed).spawn(3)
    records, covs = [], []
    for filters, stream in zip(forming_filters(params), streams):
        rec, joint = _component_records(filters, np.random.Generator(np.random.PCG64(stream)),
                                        n_samples)
        records.append(rec)
        covs.append(interval_covariances(filters, joint))
    unit = np.stack(records, axis=2)
    unit.setflags(write=False)
    interval_cov = np.concatenate(covs, axis=1)
    interval_cov.setflags(write=False)
    return TurbulenceField(params=params, seed=seed, sigma_w_mps=0.1 * w20_mps(params.level),
                           unit_uvw=unit, interval_cov=interval_cov)
