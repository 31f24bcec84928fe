"""The player node on DDS: paced playback with /clock, topic selection, start offset and
loop; a participant that never acks is reported; bad parameters are named.

The lockstep replay into fresh navigation and guidance nodes is in test_graph_bag.py.
"""

from __future__ import annotations

import os
import subprocess
import time

import pytest

from airdrop_gnc.traces.writer import SegmentedBagWriter, default_typestore, topics_from_table
from msg_adapters import graph_messages as gm
from msg_adapters import messages as mm

TICKS, TICK_S = 60, 0.01


def _domain(k: int) -> int:
    return (int(os.environ.get('ROS_DOMAIN_ID', '11')) + 53 + 7 * k) % 200 + 1


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    """0.6 s of a recording: /clock, IMU and baro every tick."""
    ts = default_typestore()
    T = mm.rosbags_types(ts)
    path = tmp_path_factory.mktemp('play') / 'rec'
    topics = ['/clock', '/sensors/imu', '/sensors/baro']
    with SegmentedBagWriter(path, topics_from_table(topics), fsync=False) as w:
        for k in range(TICKS):
            t = k * TICK_S
            t_ns = int(round(t * 1e9))
            for topic, msg in (('/sensors/imu', mm.imu_msg(T, t, [0, 0, 0], [0, 0, 9.8])),
                               ('/sensors/baro', mm.baro_msg(T, t, 9e4 + k)),
                               ('/clock', gm.clock_msg(T, t))):
                w.write(topic, t_ns, bytes(ts.serialize_cdr(msg, msg.__msgtype__)))
    return path


class _Session:
    """A private rclpy context with a player and a listener in one executor."""

    def __init__(self, domain_id, overrides):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter

        from airdrop_gnc.nodes.player_node import PlayerNode
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.player = PlayerNode(context=self.context, parameter_overrides=[
            Parameter(k, value=v) for k, v in overrides.items()])
        self.listener = rclpy.create_node('player_test_listener', context=self.context)
        self.got = {'/clock': [], '/sensors/baro': [], '/sensors/imu': [], '/diagnostics': []}
        from airdrop_gnc.graph import topics as tp
        from airdrop_gnc.nodes.base import message_class, qos_for
        for name in self.got:
            t = tp.BY_NAME[name]
            self.listener.create_subscription(message_class(t.type), name,
                                              lambda m, n=name: self.got[n].append(m),
                                              qos_for(t))
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.player)
        self.executor.add_node(self.listener)

    def spin(self, wall_s: float):
        end = time.monotonic() + wall_s
        while time.monotonic() < end and not self.player.stopped:
            self.executor.spin_once(timeout_sec=0.01)

    def close(self):
        self.executor.shutdown()
        self.player.destroy_node()
        self.listener.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def test_paced_playback_with_offset_selection_and_loop(bag):
    s = _Session(_domain(1), {'path': str(bag), 'lockstep': False, 'rate': 2.0,
                              'start_offset_s': 0.2, 'loop': True,
                              'topics': ['/sensors/baro']})
    try:
        t0 = time.monotonic()
        s.spin(2.0)
        wall = time.monotonic() - t0
    finally:
        s.close()
    clock = [gm.clock_from_msg(m) for m in s.got['/clock']]
    assert clock, 'no /clock received'
    assert min(clock) == pytest.approx(0.2) and max(clock) == pytest.approx(0.59)
    restarts = sum(1 for a, b in zip(clock, clock[1:]) if b < a)
    assert restarts >= 1, 'the loop never started over'
    # a pass is 0.4 s of bag at rate 2: the player never runs ahead of its schedule
    assert restarts <= wall / 0.2 + 1
    assert not s.got['/sensors/imu'], 'a topic that was not selected was played'
    baro = [m.fluid_pressure for m in s.got['/sensors/baro']]
    assert baro[:40] == [9e4 + k for k in range(20, TICKS)]


def test_a_participant_that_never_acks_is_reported_stale(bag):
    s = _Session(_domain(2), {'path': str(bag), 'participants': ['ghost'],
                              'stale_after_s': 0.3, 'topics': ['/sensors/imu']})
    try:
        s.spin(2.0)
    finally:
        s.close()
    stale = [st.message for arr in s.got['/diagnostics'] for st in arr.status
             if gm.diagnostic_level(st) == 'stale']
    assert stale and all(m.startswith('ghost:') for m in stale), stale
    assert not s.got['/clock'], 'a step was played before the participant was ready'


@pytest.mark.parametrize('overrides, field', [
    ({}, 'path'),
    ({'path': '/nonexistent/bag'}, 'no such bag'),
    ({'lockstep': False, 'rate': 0.0}, 'rate'),
    ({'loop': True}, 'loop'),
    ({'topics': ['/clock']}, '/clock'),
    ({'topics': ['/sensors/mag']}, '/sensors/mag'),
    ({'start_offset_s': 9.0}, 'past the end'),
    ({'participants': ['']}, 'participants'),
])
def test_bad_parameters_are_named(bag, overrides, field):
    import rclpy
    from rclpy.parameter import Parameter

    from airdrop_gnc.nodes.player_node import PlayerNode
    values = {'path': str(bag), 'topics': ['/sensors/imu'], **overrides}
    if overrides == {}:
        values = {}
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=_domain(3))
    try:
        with pytest.raises(ValueError, match=field):
            PlayerNode(context=context,
                       parameter_overrides=[Parameter(k, value=v) for k, v in values.items()])
    finally:
        rclpy.try_shutdown(context=context)


def test_the_executable_exits_2_on_a_missing_bag(tmp_path):
    from airdrop_gnc.graph.processes import executable, graph_environment
    res = subprocess.run(executable('player') + ['--ros-args', '-p',
                                                 f'path:={tmp_path / "none"}'],
                         env=graph_environment(_domain(4)), capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 2, (res.stdout, res.stderr)
    assert 'no such bag' in res.stderr and 'path' in res.stderr


def test_a_paced_playback_ends_with_every_message_delivered_then_exits(bag):
    s = _Session(_domain(5), {'path': str(bag), 'lockstep': False, 'rate': 4.0,
                              'topics': ['/sensors/baro', '/sensors/imu']})
    try:
        s.spin(20.0)                    # until the player stops itself
        assert s.player.stopped, 'the player did not finish'
        s.spin(0.2)
    finally:
        s.close()
    assert [m.fluid_pressure for m in s.got['/sensors/baro']] == [9e4 + k for k in range(TICKS)]
    assert len(s.got['/sensors/imu']) == TICKS
    assert gm.clock_from_msg(s.got['/clock'][-1]) == pytest.approx((TICKS - 1) * TICK_S)
    done = [st for arr in s.got['/diagnostics'] for st in arr.status
            if st.message == 'playback finished']
    assert done and {kv.key: kv.value for kv in done[0].values}['steps'] == str(TICKS)
