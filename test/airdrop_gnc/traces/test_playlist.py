"""The player's steps from a bag, and their pacing (no DDS)."""

from __future__ import annotations

import pytest

from airdrop_gnc.traces.errors import BagMissingTopicsError
from airdrop_gnc.traces.playlist import Playback, PlayStep, load_playlist
from airdrop_gnc.traces.reader import open_bag
from airdrop_gnc.traces.writer import SegmentedBagWriter, topics_from_table
from msg_adapters import graph_messages as gm
from msg_adapters import messages as mm

TICK_S = 0.01
TICKS = 60


def _bag(path, kit, clock=True):
    """60 ticks of a recording: /clock each tick, IMU each tick, baro every 4th tick,
    truth odometry each tick; stamps = the tick that took them."""
    ts, T = kit.store
    topics = ['/sensors/imu', '/sensors/baro', '/sim/truth/odom'] + (['/clock'] if clock else [])
    with SegmentedBagWriter(path, topics_from_table(topics), segment_s=0.2, fsync=False) as w:
        for k in range(TICKS):
            t = k * TICK_S
            t_ns = kit.ns(t)
            w.write('/sensors/imu', t_ns, kit.cdr(ts, mm.imu_msg(T, t, [k, 0, 0], [0, 0, 9.8])))
            if k % 4 == 1:
                w.write('/sensors/baro', t_ns, kit.cdr(ts, mm.baro_msg(T, t - 0.005, 9e4 + k)))
                w.write('/sensors/baro', t_ns, kit.cdr(ts, mm.baro_msg(T, t, 9e4 + k + 0.5)))
            w.write('/sim/truth/odom', t_ns, kit.cdr(ts, mm.odometry_msg(
                T, t, [0, 0, -k], [0, 0, 1], [1, 0, 0, 0], [0, 0, 0])))
            if clock:
                w.write('/clock', t_ns, kit.cdr(ts, gm.clock_msg(T, t)))
    return open_bag(path)


def _decode(kit, topic, raw):
    ts, _ = kit.store
    return ts.deserialize_cdr(raw, {'/sensors/imu': 'sensor_msgs/msg/Imu',
                                    '/sensors/baro': 'sensor_msgs/msg/FluidPressure'}[topic])


def test_one_step_per_recorded_tick_with_that_ticks_messages_in_order(tmp_path, kit):
    with _bag(tmp_path / 'b', kit) as bag:
        steps = load_playlist(bag, ['/sensors/imu', '/sensors/baro'])
    assert [s.t_ns for s in steps] == [kit.ns(k * TICK_S) for k in range(TICKS)]
    for k, s in enumerate(steps):
        topics = [t for t, _ in s.messages]
        assert sorted(topics) == sorted(['/sensors/imu'] + ['/sensors/baro'] * 2 * (k % 4 == 1))
        assert _decode(kit, '/sensors/imu', dict(s.messages)['/sensors/imu']) \
            .angular_velocity.x == pytest.approx(k)
        baro = [_decode(kit, t, raw).fluid_pressure for t, raw in s.messages
                if t == '/sensors/baro']
        assert baro == ([9e4 + k, 9e4 + k + 0.5] if k % 4 == 1 else [])
    assert all('/sim/truth/odom' not in dict(s.messages) for s in steps)


def test_the_start_offset_skips_the_beginning(tmp_path, kit):
    with _bag(tmp_path / 'b', kit) as bag:
        steps = load_playlist(bag, ['/sensors/imu'], start_offset_s=0.25)
        assert steps[0].t_ns == kit.ns(0.25) and len(steps) == TICKS - 25
        with pytest.raises(ValueError, match='past the end'):
            load_playlist(bag, ['/sensors/imu'], start_offset_s=5.0)
        with pytest.raises(ValueError, match='start_offset_s'):
            load_playlist(bag, ['/sensors/imu'], start_offset_s=-1.0)


def test_without_a_clock_the_steps_are_the_selected_stamps(tmp_path, kit):
    with _bag(tmp_path / 'b', kit, clock=False) as bag:
        steps = load_playlist(bag, ['/sensors/baro'])
    assert [s.t_ns for s in steps] == [kit.ns(k * TICK_S) for k in range(TICKS) if k % 4 == 1]


def test_bad_selections_are_refused_by_name(tmp_path, kit):
    with _bag(tmp_path / 'b', kit) as bag:
        with pytest.raises(BagMissingTopicsError, match='/sensors/mag'):
            load_playlist(bag, ['/sensors/imu', '/sensors/mag'])
        with pytest.raises(ValueError, match='/clock'):
            load_playlist(bag, ['/clock'])
        with pytest.raises(ValueError, match='no topic'):
            load_playlist(bag, [])


def _steps(n, dt_s=0.1):
    return [PlayStep(int(round(k * dt_s * 1e9)), ()) for k in range(n)]


def test_rate_paces_the_steps_on_the_wall_clock():
    p = Playback(_steps(5), rate=2.0)           # 0.1 s of sim = 0.05 s of wall
    assert p.due(100.0).t_ns == 0
    assert p.due(100.04) is None
    assert p.due(100.05).t_ns == int(0.1e9)
    # late: the overdue steps come one call after another, none skipped
    assert [p.due(100.5).t_ns for _ in range(3)] == [int(0.2e9), int(0.3e9), int(0.4e9)]
    assert p.due(100.6) is None and p.finished


def test_rate_zero_plays_as_asked_and_loop_starts_over():
    p = Playback(_steps(3), rate=0.0, loop=True)
    got = [p.due(0.0).t_ns for _ in range(7)]
    assert got == [0, int(0.1e9), int(0.2e9)] * 2 + [0]
    assert p.loops == 2
    q = Playback(_steps(2), rate=1.0, loop=True)
    assert q.due(0.0) is not None and q.due(0.1) is not None
    assert q.due(5.0).t_ns == 0 and q.loops == 1     # the new pass re-bases its wall clock
    assert q.due(5.05) is None and q.due(5.1).t_ns == int(0.1e9)


@pytest.mark.parametrize('rate', [-1.0, float('nan'), float('inf')])
def test_a_bad_rate_is_refused(rate):
    with pytest.raises(ValueError, match='rate'):
        Playback(_steps(2), rate=rate)
