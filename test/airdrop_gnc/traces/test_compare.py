"""Comparing a recorded estimate with its replay (synthetic bags)."""

from __future__ import annotations

import math

import pytest

from airdrop_gnc.traces.compare import compare_estimates
from airdrop_gnc.traces.errors import BagMissingTopicsError
from airdrop_gnc.traces.writer import SegmentedBagWriter, topics_from_table
from msg_adapters import messages as mm


def _write(path, kit, *, start=0, shift_m=0.0, shift_from=10**9, yaw_deg=0.0, wind_e=5.0,
           odom=True):
    ts, T = kit.store
    topics = ['/nav/wind'] + (['/nav/odom'] if odom else [])
    with SegmentedBagWriter(path, topics_from_table(topics), fsync=False) as w:
        for k in range(start, 50):
            t = k * 0.1
            if odom:
                north = k + (shift_m if k >= shift_from else 0.0)
                yaw = yaw_deg if k >= shift_from else 0.0
                w.write('/nav/odom', kit.ns(t), kit.cdr(ts, mm.odometry_msg(
                    T, t, [north, 0.0, -100.0], [1.0, 0.0, 0.0], kit.yaw_quat(90.0 + yaw),
                    [0, 0, 0])))
            if k % 5 == 0:
                w.write('/nav/wind', kit.ns(t), kit.cdr(ts, mm.wind_msg(T, t, [0.0, wind_e, 0.0])))
    return path


def test_an_identical_replay(tmp_path, kit):
    a, b = _write(tmp_path / 'a', kit), _write(tmp_path / 'b', kit)
    c = compare_estimates(a, b)
    assert c['recorded_count'] == c['replayed_count'] == c['common_count'] == 50
    assert c['identical_messages'] == 50
    assert c['max_position_diff_m'] == 0.0 and c['max_attitude_diff_deg'] == 0.0
    assert c['max_wind_diff_mps'] == 0.0 and c['wind_common_count'] == 10
    assert c['topics']['/nav/odom'] == {'recorded': 50, 'replayed': 50, 'identical': 50}


def test_differences_are_measured(tmp_path, kit):
    a = _write(tmp_path / 'a', kit)
    b = _write(tmp_path / 'b', kit, shift_m=1.5, shift_from=30, yaw_deg=2.0, wind_e=5.25)
    c = compare_estimates(a, b)
    assert c['identical_messages'] == 30
    assert c['max_position_diff_m'] == pytest.approx(1.5)
    assert c['max_velocity_diff_mps'] == pytest.approx(0.0, abs=1e-12)
    assert c['max_attitude_diff_deg'] == pytest.approx(2.0, abs=1e-6)
    assert c['max_wind_diff_mps'] == pytest.approx(0.25)
    assert c['topics']['/nav/wind']['identical'] == 0


def test_a_replay_from_an_offset_compares_what_it_covers(tmp_path, kit):
    c = compare_estimates(_write(tmp_path / 'a', kit), _write(tmp_path / 'b', kit, start=20))
    assert c['common_count'] == 30 and c['identical_messages'] == 30
    assert c['common_span_s'] == [pytest.approx(2.0), pytest.approx(4.9)]
    assert c['topics']['/nav/odom'] == {'recorded': 50, 'replayed': 30, 'identical': 30}
    assert not math.isnan(c['max_position_diff_m'])


def test_a_bag_without_an_estimate_is_refused(tmp_path, kit):
    with pytest.raises(BagMissingTopicsError, match='/nav/odom'):
        compare_estimates(_write(tmp_path / 'a', kit), _write(tmp_path / 'b', kit, odom=False))
