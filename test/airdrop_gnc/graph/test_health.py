"""HealthMonitor: which expected nodes have gone quiet (wall-time heartbeats)."""

import pytest

from airdrop_gnc.graph.health import HealthMonitor

NODES = ('dynamics', 'navigation', 'guidance')


def monitor(stale_after_s=3.0, started_s=100.0):
    return HealthMonitor(NODES, stale_after_s, started_s)


def test_nothing_stale_right_after_start():
    m = monitor()
    assert m.stale(100.0) == {}
    assert m.stale(103.0) == {}          # exactly the limit is not stale yet


def test_never_heard_nodes_count_from_the_start():
    m = monitor()
    assert m.stale(103.5) == {n: 3.5 for n in NODES}


def test_heartbeats_keep_nodes_fresh_and_report_quiet_time():
    m = monitor()
    m.heard('dynamics', 102.0)
    m.heard('navigation', 101.0)
    assert m.stale(104.5) == {'navigation': 3.5, 'guidance': 4.5}
    m.heard('navigation', 104.5)
    m.heard('guidance', 104.5)
    assert m.stale(105.0) == {}
    assert m.stale(105.5) == {'dynamics': 3.5}
    assert m.stale(108.0) == {'dynamics': 6.0, 'navigation': 3.5, 'guidance': 3.5}


def test_latest_heartbeat_wins():
    m = monitor()
    m.heard('dynamics', 110.0)
    m.heard('dynamics', 101.0)   # recorded as given (the caller's clock is monotonic)
    assert m.last_seen_s == {'dynamics': 101.0}
    assert 'dynamics' in m.stale(104.25)
    assert m.stale(104.25)['dynamics'] == 3.25


def test_unexpected_nodes_are_not_monitored():
    m = monitor()
    m.heard('stranger', 100.0)
    assert 'stranger' not in m.stale(1000.0)
    assert set(m.stale(1000.0)) == set(NODES)


def test_only_stale_nodes_are_listed_with_their_quiet_time():
    m = HealthMonitor(('a', 'b'), 0.5, 0.0)
    m.heard('a', 1.0)
    out = m.stale(1.25)
    assert out == {'b': 1.25}
    assert out['b'] == pytest.approx(1.25, abs=0.0)


def test_no_expected_nodes_never_stale():
    assert HealthMonitor((), 1.0, 0.0).stale(1e9) == {}
