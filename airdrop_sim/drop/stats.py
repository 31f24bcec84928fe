"""Statistics of drops: navigation error of one drop, accuracy over a seeded batch."""

from __future__ import annotations

import math

import numpy as np


def navigation_errors(record: dict) -> dict:
    """RMS and max errors of the navigation estimate against the truth over a drop.

    Samples before the filter started (NaN estimate) are left out.  Heading error is
    wrapped to [-180, 180) deg.
    """
    est = record['nav_position_ned_m']
    ok = np.all(np.isfinite(est), axis=1)
    if not np.any(ok):
        raise ValueError('the navigation never produced an estimate')
    dp = est[ok] - record['truth_position_ned_m'][ok]
    dv = record['nav_velocity_ned_mps'][ok] - record['truth_velocity_ned_mps'][ok]
    dh = (record['nav_heading_rad'][ok] - record['truth_heading_rad'][ok] + math.pi) \
        % (2 * math.pi) - math.pi
    horiz = np.hypot(dp[:, 0], dp[:, 1])
    return {
        'horizontal_rms_m': float(np.sqrt(np.mean(horiz ** 2))),
        'horizontal_max_m': float(horiz.max()),
        'vertical_rms_m': float(np.sqrt(np.mean(dp[:, 2] ** 2))),
        'velocity_rms_mps': float(np.sqrt(np.mean(np.sum(dv ** 2, axis=1)))),
        'heading_rms_deg': float(np.degrees(np.sqrt(np.mean(dh ** 2)))),
    }


def accuracy(misses_m) -> dict:
    """Median, 95th percentile, worst and CEP (50 % circle = median radial miss)."""
    m = np.asarray(misses_m, dtype=float)
    if m.size == 0 or not np.all(np.isfinite(m)):
        raise ValueError('accuracy needs at least one finite miss distance')
    return {'drops': int(m.size), 'median_m': float(np.median(m)),
            'p95_m': float(np.percentile(m, 95)), 'worst_m': float(m.max()),
            'mean_m': float(m.mean())}


def floor_medians(drops) -> dict[float, float]:
    """Median over drops of the miss [m] left if guidance stopped correcting T seconds
    out (the drops' ``uncorrected_miss``), by T [s]; horizons some drop lacks are left
    out."""
    by_horizon: dict[float, list] = {}
    for d in drops:
        for row in d['uncorrected_miss']:
            by_horizon.setdefault(float(row['horizon_s']), []).append(
                math.hypot(*row['miss_ne_m']))
    n = len(drops)
    return {h: float(np.median(v)) for h, v in sorted(by_horizon.items()) if len(v) == n}
