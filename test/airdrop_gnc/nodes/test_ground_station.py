"""The operator's command line against a ground station on DDS: a request is repeated
until the station confirms it, the station takes it once, and an unheard request fails
clearly.

The station runs in this process (private context, real-time mode) with a test publisher
issuing its ticks; the operator is the installed ``ground_station --send`` in a
subprocess, as an operator would start it.
"""

from __future__ import annotations

import json
import os
import subprocess
import threading
import time

import pytest

pytestmark = pytest.mark.slow


def _domain(k: int) -> int:
    return (int(os.environ.get('ROS_DOMAIN_ID', '13')) + 97 + 5 * k) % 200 + 1


class _Station:
    """A ground station with zero latency, a tick source and an uplink listener."""

    def __init__(self, domain_id):
        import rclpy
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.parameter import Parameter

        from airdrop_gnc.graph import topics as tp
        from airdrop_gnc.nodes.base import message_class, qos_for
        from airdrop_gnc.nodes.ground_station_node import GroundStationNode
        from msg_adapters.messages import rclpy_types
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.station = GroundStationNode(context=self.context, parameter_overrides=[
            Parameter('lockstep', value=False), Parameter('latency_s', value=0.0)])
        self.helper = rclpy.create_node('station_test', context=self.context)
        tick = tp.BY_NAME[tp.LOCKSTEP_TICK]
        self.tick_pub = self.helper.create_publisher(message_class(tick.type), tick.name,
                                                     qos_for(tick))
        self.uplink = []
        up = tp.BY_NAME['/ground/uplink']
        self.helper.create_subscription(message_class(up.type), up.name, self.uplink.append,
                                        qos_for(up))
        self.types = rclpy_types()
        self.step = 0
        self.ticking = False
        self.helper.create_timer(0.05, self._tick)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.station)
        self.executor.add_node(self.helper)
        self._run = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _tick(self):
        from airdrop_gnc.graph.lockstep import Tick
        from msg_adapters import graph_messages as gm
        if self.ticking:
            self.step += 1
            self.tick_pub.publish(gm.lockstep_tick_msg(self.types,
                                                       Tick(self.step, 0.05 * self.step, {})))

    def _spin(self):
        while self._run:
            self.executor.spin_once(timeout_sec=0.02)

    def close(self):
        self._run = False
        self.thread.join(5.0)
        self.executor.shutdown()
        self.station.destroy_node()
        self.helper.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def _send(domain_id, request: dict, timeout_s: float):
    from airdrop_gnc.graph.processes import executable, graph_environment
    return subprocess.Popen(
        executable('ground_station') + ['--send', json.dumps(request),
                                        '--timeout', str(timeout_s)],
        env=graph_environment(domain_id), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        text=True)


def test_a_request_sent_before_the_station_listens_is_taken_once():
    domain = _domain(0)
    request = {'kind': 'new_target', 'target_enu_m': [-60.0, 40.0]}
    sender = _send(domain, request, 60.0)
    time.sleep(2.0)              # the operator is up first; the station joins late
    station = _Station(domain)
    try:
        time.sleep(2.0)          # repeats pile up while the station has no tick to take them
        station.ticking = True
        out, err = sender.communicate(timeout=60)
        assert sender.returncode == 0, err
        assert 'operator new_target sent' in out
        time.sleep(1.0)
        assert len(station.uplink) == 1, [m.data for m in station.uplink]
        from msg_adapters import graph_messages as gm
        cmd = gm.ground_command_from_json(station.uplink[0].data)
        assert cmd.kind == 'new_target' and cmd.target_ne_m == (40.0, -60.0)
        assert cmd.seq == 0
    finally:
        sender.kill()
        station.close()


def test_an_unheard_request_fails_and_says_so():
    sender = _send(_domain(1), {'kind': 'abort'}, 2.0)
    out, err = sender.communicate(timeout=60)
    assert sender.returncode == 1
    assert 'no ground station confirmed request' in err and 'within 2 s' in err


@pytest.mark.parametrize('argv,message', [
    (['--send', '{"kind": "abort", "request_id": ""}'], 'request_id must be a non-empty'),
    (['--send', '{"kind": "nope"}'], 'kind must be one of'),
    (['--send', '{"kind": "abort"}', '--timeout', 'soon'], '--timeout needs seconds'),
    (['--send'], 'needs a JSON request'),
])
def test_a_malformed_request_is_refused_before_anything_is_sent(argv, message):
    from airdrop_gnc.graph.processes import executable, graph_environment
    res = subprocess.run(executable('ground_station') + argv, env=graph_environment(_domain(2)),
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == 2 and message in res.stderr, res.stderr
