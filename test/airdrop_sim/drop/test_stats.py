"""Accuracy and navigation-error statistics of drops, on hand-made data."""

import math

import numpy as np
import pytest

from airdrop_sim.cli.batch import seed_range
from airdrop_sim.drop.stats import accuracy, navigation_errors


def test_accuracy_figures():
    a = accuracy([1.0, 2.0, 3.0, 4.0, 100.0])
    assert a == {'drops': 5, 'median_m': 3.0, 'p95_m': pytest.approx(80.8), 'worst_m': 100.0,
                 'mean_m': 22.0}
    with pytest.raises(ValueError, match='finite'):
        accuracy([1.0, float('nan')])
    with pytest.raises(ValueError):
        accuracy([])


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
