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


def median_interval(values, confidence: float = 0.95) -> tuple[float, float] | None:
    """Distribution-free interval [x_(k), x_(n+1-k)] (order statistics, 1-based) that
    holds the population median with at least ``confidence``: the largest k with
    P(Binomial(n, 1/2) < k) <= (1 - confidence) / 2.  None when there are too few
    values for any such interval (n < 6 at 95 %).  A 40-drop batch whose sorted misses
    are m_1..m_40 gives [m_14, m_27]: the width is what a change of guidance must beat
    before its median tells anything."""
    x = np.sort(np.asarray(values, dtype=float))
    if not 0.0 < confidence < 1.0:
        raise ValueError(f'confidence must be in (0, 1), got {confidence!r}')
    n = x.size
    tail = (1.0 - confidence) / 2.0
    cdf, k = 0.0, 0                       # cdf = P(B <= k - 1)
    while k < n:
        nxt = cdf + math.comb(n, k) / 2 ** n      # exact ints: 0.5 ** n underflows
        if nxt > tail:
            break
        cdf, k = nxt, k + 1
    if k == 0:
        return None
    return float(x[k - 1]), float(x[n - k])


def accuracy(misses_m) -> dict:
    """Median (the CEP: 50 % circle), its distribution-free 95 % interval
    (``median_interval``; None below six drops), 95th percentile, worst and mean."""
    m = np.asarray(misses_m, dtype=float)
    if m.size == 0 or not np.all(np.isfinite(m)):
        raise ValueError('accuracy needs at least one finite miss distance')
    ci = median_interval(m)
    return {'drops': int(m.size), 'median_m': float(np.median(m)),
            'median_ci95_m': None if ci is None else list(ci),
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


def final_approach_times(drops) -> dict | None:
    """How long before touchdown [s] each drop began its last ``final_approach`` (its
    summary's ``phases`` and ``flight_time_s``): the median, the shortest and the longest,
    over the drops that flew one (``drops``: how many).  None if none did."""
    times = []
    for d in drops:
        starts = [p['start_s'] for p in d['phases'] if p['name'] == 'final_approach']
        if starts:
            times.append(float(d['flight_time_s']) - float(starts[-1]))
    if not times:
        return None
    return {'drops': len(times), 'median_s': float(np.median(times)),
            'min_s': float(min(times)), 'max_s': float(max(times))}
