"""Whole-run step-lateness statistics of the real-time loop."""

import math

import numpy as np
import pytest

from airdrop_gnc.graph.jitter import JitterStats


def test_percentiles_match_numpy_to_a_bin():
    rng = np.random.default_rng(3)
    late = np.concatenate([rng.exponential(0.02, 19000), rng.uniform(1.0, 4.0, 1000)])
    s = JitterStats(deadline_ms=1.0)
    for x in late:
        s.add(float(x))
    for q in (50, 90, 99, 99.9):
        assert s.percentile_ms(q) == pytest.approx(np.percentile(late, q), abs=0.011), q
    assert s.missed == int(np.sum(late > 1.0)) and s.count == 20000
    assert s.max_ms == pytest.approx(late.max())


def test_early_wakeups_are_on_time_and_huge_delays_are_kept():
    s = JitterStats(deadline_ms=1.0, max_ms=10.0)
    assert math.isnan(s.percentile_ms(50))
    for x in (-0.05, 0.0, 0.0, 250.0):
        s.add(x)
    assert s.percentile_ms(50) == pytest.approx(0.01)
    assert s.percentile_ms(100) == 250.0 and s.missed == 1


@pytest.mark.parametrize('args', [(0.0,), (1.0, 0.0), (1.0, 0.5, 0.1)])
def test_bad_settings_are_refused(args):
    with pytest.raises(ValueError, match='JitterStats'):
        JitterStats(*args)
