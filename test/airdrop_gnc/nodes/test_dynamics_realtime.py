"""The dynamics node in real time, under a private rclpy context and domain id: the frames'
messages go out through the publish queue, spread over the following steps, yet every
sample is published once, in order, and at a stop or at touchdown nothing stays behind.

The node runs alone (``wait_for_inputs:=false``) at a 2 ms step with frames every 10 ms;
what it sends is recorded where it publishes, so DDS delivery does not enter the check.
"""

import dataclasses
import os
import time

import numpy as np
import pytest
import yaml

from airdrop_gnc.graph import topics as tp
from airdrop_sim.model.presets import load_params
from airdrop_sim.params_io import to_mapping

pytestmark = pytest.mark.slow

STEP_S = 0.002
SENSOR_TOPICS = ('/sensors/imu', '/sensors/gnss/fix', '/sensors/gnss/vel', '/sensors/baro',
                 '/sensors/mag')
FRAME_TOPICS = ('/sim/truth/odom', '/sim/truth/wind', '/sim/truth/dynamic_pressure', tp.CLOCK)


def _domain() -> int:
    return (int(os.environ.get('ROS_DOMAIN_ID', '11')) + 151) % 200 + 1


def _stamp(topic, msg) -> float:
    if topic == tp.CLOCK:
        s = msg.clock
    elif topic == tp.LOCKSTEP_TICK:
        from msg_adapters import graph_messages as gm
        return float(gm.lockstep_tick_from_msg(msg).step)
    else:
        s = msg.header.stamp
    return s.sec + 1e-9 * s.nanosec


def _run(tmp_path, monkeypatch, *, land_at_s=None, stop_at_s=1.5, extra=()):
    """Run the node until it lands at ``land_at_s`` (a forced touchdown) or is stopped at
    ``stop_at_s``; (what it sent in order as (topic, stamp), the node's last time, the
    preset file)."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from airdrop_gnc.nodes.dynamics_node import DynamicsNode

    class Recording(DynamicsNode):
        def __init__(self, **kw):
            self.sent = []
            super().__init__(**kw)

        def _send(self, topic, msg):
            super()._send(topic, msg)
            self.sent.append((topic, _stamp(topic, msg)))

        def report(self, level, message, **values):
            super().report(level, message, **values)
            self.sent.append(('report', message))

        def _advance(self, publish=True):
            frame = super()._advance(publish)
            if land_at_s is not None and frame.t_s >= land_at_s - 1e-9:
                self.stage.touchdown_s = frame.t_s
                frame = dataclasses.replace(frame, touchdown_s=frame.t_s)
            return frame

    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    preset = to_mapping(load_params('gpdas'))
    preset['integration']['step_s'] = STEP_S
    (tmp_path / 'preset.yaml').write_text(yaml.safe_dump(preset))
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=_domain())
    node = None
    try:
        node = Recording(context=context, parameter_overrides=[
            Parameter('preset', value=str(tmp_path / 'preset.yaml')),
            Parameter('scenario', value='steady_wind'), Parameter('tick_s', value=STEP_S),
            Parameter('lockstep', value=False), Parameter('wait_for_inputs', value=False),
            Parameter('publish_period_s', value=0.01)] + [
                Parameter(k, value=v) for k, v in extra])
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        end = time.monotonic() + 60.0
        while not node.stage.landed and node.t_s < stop_at_s:
            assert time.monotonic() < end, 'the real-time loop did not advance'
            executor.spin_once(timeout_sec=0.05)
        node.on_shutdown()                 # stops the loop and waits for its last sends
        assert not node._thread.is_alive()
        return node.sent, node.stage.t_s, tmp_path / 'preset.yaml'
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def _samples(preset_path, t_end_s):
    """The sensor stamps a plain DynamicsStage gives over the same steps."""
    from airdrop_sim.drop.stages.dynamics import DynamicsStage
    from airdrop_sim.scenario import load_scenario
    stage = DynamicsStage(load_params(str(preset_path)), load_scenario('steady_wind'), 0,
                          STEP_S)
    frames = [stage.start()]
    while frames[-1].t_s < t_end_s - 1e-9:
        frames.append(stage.advance(np.zeros(2)))
    out = {topic: [] for topic in SENSOR_TOPICS}
    for f in frames:
        for kind, topics in (('imu', ['/sensors/imu']), ('baro', ['/sensors/baro']),
                             ('magnetometer', ['/sensors/mag']),
                             ('gnss', ['/sensors/gnss/fix', '/sensors/gnss/vel'])):
            for sample in getattr(f, kind):
                for topic in topics:
                    out[topic].append(sample.t_s)
    return out


def _check_complete_and_ordered(sent, t_end_s, preset_path):
    by_topic = {}
    for topic, stamp in sent:
        by_topic.setdefault(topic, []).append(stamp)
    # every sample the physics made, once, in order
    for topic, stamps in _samples(preset_path, t_end_s).items():
        assert len(stamps) > 3, topic
        assert by_topic[topic] == pytest.approx(stamps, abs=1e-9), topic
    for topic in FRAME_TOPICS:
        stamps = by_topic[topic]
        assert all(b > a for a, b in zip(stamps, stamps[1:])), topic
        assert stamps[-1] == pytest.approx(t_end_s, abs=1e-9), topic    # the last frame is out
    ticks = by_topic[tp.LOCKSTEP_TICK]
    assert ticks == [float(k) for k in range(len(ticks))]
    # every frame ends with its /clock and tick: nothing of a frame overtakes them
    assert sent[-2][0] == tp.CLOCK and sent[-1][0] == tp.LOCKSTEP_TICK


def test_realtime_stop_publishes_every_sample_in_order(tmp_path, monkeypatch):
    sent, t_end, preset = _run(tmp_path, monkeypatch, stop_at_s=1.5)
    assert t_end >= 1.5
    _check_complete_and_ordered(sent, t_end, preset)


def test_realtime_touchdown_publishes_everything_pending_then_the_touchdown(tmp_path,
                                                                          monkeypatch):
    sent, t_end, preset = _run(tmp_path, monkeypatch, land_at_s=1.203)
    assert t_end == pytest.approx(1.204)       # the first step end at or after 1.203 s
    _check_complete_and_ordered(sent, t_end, preset)
    reports = [i for i, (topic, _) in enumerate(sent) if topic == 'report']
    assert [sent[i][1] for i in reports] == ['touchdown']
    # the touchdown frame is the last: after the report only its /clock and tick
    assert reports[0] == len(sent) - 3


def test_a_refused_realtime_priority_is_reported_and_the_loop_runs_on(tmp_path, monkeypatch):
    import os

    def refuse(*args):
        raise PermissionError(1, 'Operation not permitted')
    monkeypatch.setattr(os, 'sched_setscheduler', refuse)
    sent, t_end, preset = _run(tmp_path, monkeypatch, stop_at_s=1.0,
                               extra=[('realtime_priority', 40)])
    reports = [m for topic, m in sent if topic == 'report']
    assert any('realtime_priority 40 refused' in m and 'normal priority' in m
               for m in reports), reports
    _check_complete_and_ordered(sent, t_end, preset)


def test_a_realtime_priority_out_of_range_is_named(tmp_path, monkeypatch):
    with pytest.raises(ValueError, match='realtime_priority'):
        _run(tmp_path, monkeypatch, extra=[('realtime_priority', 120)])
