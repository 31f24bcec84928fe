"""Compare the navigation estimates of two bags: a recorded drop and its replay.

The estimates are matched by their stamps (the estimate's sample time), so a replay
started with an offset compares over the part it covers.
"""

from __future__ import annotations

from collections import Counter

import numpy as np

from airdrop_gnc.traces.errors import BagMissingTopicsError
from airdrop_gnc.traces.reader import Bag, open_bag
from msg_adapters import messages as mm

__all__ = ['compare_estimates', 'canonical_cdr', 'NAV_ODOM', 'NAV_WIND']

NAV_ODOM, NAV_WIND = '/nav/odom', '/nav/wind'


def _quat_angle_deg(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    # 4 asin(|a - b| / 2) with b's sign matched to a's: exact 0 for equal quaternions
    sign = np.where(np.sum(a * b, axis=1) < 0.0, -1.0, 1.0)[:, None]
    chord = np.linalg.norm(a - sign * b, axis=1)
    return np.degrees(4.0 * np.arcsin(np.clip(chord / 2.0, 0.0, 1.0)))


def _odometry(bag: Bag):
    if NAV_ODOM not in bag.topics:
        raise BagMissingTopicsError(bag.path, [NAV_ODOM])
    rows = {}
    for _, _, msg in bag.messages(NAV_ODOM):
        s = mm.odometry_to_ned(msg)
        rows[round(s.t_s * 1e9)] = (s.position_ned_m, s.velocity_ned_mps, s.quat_frd_ned)
    return rows


def _wind(bag: Bag) -> dict:
    if NAV_WIND not in bag.topics:
        return {}
    return {round(w.t_s * 1e9): w.wind_ned_mps
            for w in (mm.wind_from_msg(m) for _, _, m in bag.messages(NAV_WIND))}


def canonical_cdr(bag: Bag, topic: str, raw: bytes) -> bytes:
    """``raw`` re-serialised with zeroed alignment padding.  A DDS publisher's CDR may
    carry stale bytes in the padding after a string, and a node's own messages are
    serialised apart from what other nodes get, so equal messages need not have equal
    bytes on the wire."""
    msgtype = bag.topics[topic][0]
    return bytes(bag.typestore.serialize_cdr(bag.typestore.deserialize_cdr(raw, msgtype),
                                             msgtype))


def _raw_sequences(bag: Bag, topics) -> dict:
    return {t: [(t_ns, canonical_cdr(bag, t, raw)) for _, t_ns, raw in bag.raw_messages(t)]
            for t in topics}


def compare_estimates(recorded, replayed) -> dict:
    """How far the replay's navigation estimate is from the recorded one.

    ``recorded`` / ``replayed``: bags or paths.  Returns counts, the stamps in common,
    ``identical_messages`` (same CDR bytes at the same bag stamp), the largest
    differences over the common stamps: position [m], velocity [m/s], attitude [deg],
    wind [m/s], and per topic of the replay (but ``/clock``) found in both bags:
    ``{"recorded", "replayed", "identical"}`` message counts (``identical``: the same
    content, as `canonical_cdr` bytes, at the same stamp).  Raises `BagMissingTopicsError` when either lacks
    ``/nav/odom`` and ValueError when they share no estimate stamp.
    """
    a_bag = recorded if isinstance(recorded, Bag) else open_bag(recorded)
    b_bag = replayed if isinstance(replayed, Bag) else open_bag(replayed)
    try:
        a, b = _odometry(a_bag), _odometry(b_bag)
        wa, wb = _wind(a_bag), _wind(b_bag)
        shared = sorted(t for t in set(a_bag.topics) & set(b_bag.topics) if t != '/clock')
        seq_a, seq_b = _raw_sequences(a_bag, shared), _raw_sequences(b_bag, shared)
    finally:
        if a_bag is not recorded:
            a_bag.close()
        if b_bag is not replayed:
            b_bag.close()
    common = sorted(set(a) & set(b))
    if not common:
        raise ValueError('the two bags share no /nav/odom stamp: nothing to compare')
    pa, va, qa = (np.array([a[t][i] for t in common]) for i in range(3))
    pb, vb, qb = (np.array([b[t][i] for t in common]) for i in range(3))
    wind_common = sorted(set(wa) & set(wb))
    wind_diff = (float(np.max(np.linalg.norm([wa[t] - wb[t] for t in wind_common], axis=1)))
                 if wind_common else None)
    identical = {t: sum((Counter(seq_a[t]) & Counter(seq_b[t])).values()) for t in shared}
    return {
        'recorded_count': len(a), 'replayed_count': len(b), 'common_count': len(common),
        'common_span_s': [common[0] / 1e9, common[-1] / 1e9],
        'identical_messages': identical[NAV_ODOM],
        'max_position_diff_m': float(np.max(np.linalg.norm(pa - pb, axis=1))),
        'max_velocity_diff_mps': float(np.max(np.linalg.norm(va - vb, axis=1))),
        'max_attitude_diff_deg': float(np.max(_quat_angle_deg(qa, qb))),
        'wind_common_count': len(wind_common),
        'max_wind_diff_mps': wind_diff,
        'topics': {t: {'recorded': len(seq_a[t]), 'replayed': len(seq_b[t]),
                       'identical': identical[t]}
                   for t in shared},
    }
