"""Accuracy and navigation-error statistics of drops, on hand-made data."""

import math

import numpy as np
import pytest

from airdrop_sim.cli.batch import seed_range
from airdrop_sim.drop.stats import (accuracy, final_approach_times, median_interval,
                                    navigation_errors)


def test_accuracy_figures():
    a = accuracy([1.0, 2.0, 3.0, 4.0, 100.0])
    assert a == {'drops': 5, 'median_m': 3.0, 'median_ci95_m': None,
                 'p95_m': pytest.approx(80.8), 'worst_m': 100.0, 'mean_m': 22.0}
    assert accuracy(range(1, 41))['median_ci95_m'] == [14.0, 27.0]
    with pytest.raises(ValueError, match='finite'):
        accuracy([1.0, float('nan')])
    with pytest.raises(ValueError):
        accuracy([])


def _drop(flight_s, *phases):
    return {'flight_time_s': flight_s,
            'phases': [{'name': n, 'start_s': t} for n, t in phases]}


def test_final_approach_times_count_from_the_last_final_approach_to_touchdown():
    drops = [_drop(300.0, ('homing', 0.0), ('energy_management', 15.0),
                   ('final_approach', 280.0), ('flare', 298.0)),
             # an updraft took it back to the hold: its last final counts
             _drop(320.0, ('homing', 0.0), ('energy_management', 15.0),
                   ('final_approach', 290.0), ('energy_management', 292.0),
                   ('final_approach', 310.0), ('flare', 318.0)),
             _drop(250.0, ('homing', 0.0), ('final_approach', 100.0)),
             _drop(30.0, ('homing', 0.0))]          # never reached its final
    assert final_approach_times(drops) == {'drops': 3, 'median_s': 20.0, 'min_s': 10.0,
                                           'max_s': 150.0}
    assert final_approach_times(drops[3:]) is None


@pytest.mark.parametrize('n, ranks', [(6, (1, 6)), (10, (2, 9)), (20, (6, 15)), (40, (14, 27)),
                                      (100, (40, 61))])
def test_the_median_interval_is_the_order_statistics_of_the_binomial_tables(n, ranks):
    """Ranks (1-based) of the distribution-free 95 % interval of a median, as binomial
    tables give them (n = 20: the 6th and 15th values, coverage 95.9 %)."""
    rng = np.random.default_rng(n)
    x = rng.permutation(np.arange(1.0, n + 1.0))        # value = rank, given unsorted
    assert median_interval(x) == ranks


def test_the_median_interval_holds_the_median_95_percent_of_the_time():
    rng = np.random.default_rng(3)
    held = 0
    for _ in range(2000):
        lo, hi = median_interval(rng.exponential(1.0, size=20))
        held += lo <= math.log(2.0) <= hi                   # the exponential's median
    assert 0.95 <= held / 2000 <= 0.985                     # exact coverage is 95.9 %


def test_too_few_values_give_no_interval_and_a_bad_confidence_is_named():
    assert median_interval([3.0, 1.0, 2.0, 5.0, 4.0]) is None
    assert median_interval([1.0] * 5, confidence=0.9) == (1.0, 1.0)
    with pytest.raises(ValueError, match='confidence'):
        median_interval([1.0, 2.0], confidence=1.0)


def _record(n=50):
    t = np.arange(n) * 0.1
    truth_p = np.column_stack([t, 2 * t, -100 + t])
    truth_v = np.tile([1.0, 2.0, 1.0], (n, 1))
    heading = np.full(n, math.radians(179.0))
    rec = {'t_s': t, 'truth_position_ned_m': truth_p, 'truth_velocity_ned_mps': truth_v,
           'truth_heading_rad': heading,
           'nav_position_ned_m': truth_p + [3.0, 4.0, -2.0],
           'nav_velocity_ned_mps': truth_v + [0.0, 0.0, 0.5],
           'nav_heading_rad': heading + math.radians(4.0) - 2 * math.pi}
    rec['nav_position_ned_m'][:5] = np.nan          # before the filter started
    return rec


def test_navigation_errors_leave_out_the_start_and_wrap_heading():
    e = navigation_errors(_record())
    assert e['horizontal_rms_m'] == pytest.approx(5.0)
    assert e['horizontal_max_m'] == pytest.approx(5.0)
    assert e['vertical_rms_m'] == pytest.approx(2.0)
    assert e['velocity_rms_mps'] == pytest.approx(0.5)
    assert e['heading_rms_deg'] == pytest.approx(4.0)


def test_navigation_errors_refuse_a_drop_without_estimate():
    rec = _record()
    rec['nav_position_ned_m'][:] = np.nan
    with pytest.raises(ValueError, match='never produced'):
        navigation_errors(rec)


def test_seed_ranges():
    assert seed_range('0-3') == [0, 1, 2, 3]
    assert seed_range('4,7') == [4, 7]
    import argparse
    with pytest.raises(argparse.ArgumentTypeError):
        seed_range('a-b')
