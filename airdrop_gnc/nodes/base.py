"""What every node of the graph shares: topics from the table, the lockstep follower,
health on ``/diagnostics``, and a ``main`` with a clean exit.

A node subclass names its input topics and implements ``step(tick, batch)``: ``batch``
maps each input topic to the messages that arrived for this tick, in arrival order.  In
lockstep the batch is exactly what the tick accounts for (see
``airdrop_gnc.graph.lockstep``) and the node acks the step when done; in real time it is
whatever has arrived, and nobody acks.  Topics that no lockstep participant publishes
(an operator's command) are taken as they come in both modes.
"""

from __future__ import annotations

import importlib
import os
import signal
import sys
import traceback

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

from airdrop_gnc.graph import topics as tp
from airdrop_gnc.graph.lockstep import READY_STEP, Follower, Tick
from airdrop_sim.params_io import ParameterError
from msg_adapters import graph_messages as gm
from msg_adapters.messages import rclpy_types

__all__ = ['GraphNode', 'qos_for', 'message_class', 'run_node', 'HEARTBEAT_PERIOD_S']

HEARTBEAT_PERIOD_S = 1.0
READY_PERIOD_S = 0.2


def qos_for(topic: tp.Topic) -> QoSProfile:
    if topic.qos == 'clock':
        return QoSProfile(depth=tp.QOS_DEPTH['clock'], reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)
    return QoSProfile(depth=tp.QOS_DEPTH[topic.qos], reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL,
                      history=HistoryPolicy.KEEP_LAST)


def message_class(type_name: str):
    """The rclpy class of 'pkg/msg/Name'."""
    pkg, kind, name = type_name.split('/')
    return getattr(importlib.import_module(f'{pkg}.{kind}'), name)


class GraphNode(Node):
    """Base of the airdrop nodes.

    Args:
        name: node name (also its name in the lockstep handshake and on /diagnostics).
        inputs: topics ``step`` consumes.
        untracked: inputs published outside the lockstep (taken as they come).
        outputs: topics the node publishes (default: those the table gives it).
        participant: takes part in the lockstep handshake (acks steps).
        leader: issues the ticks (the dynamics) instead of listening to them.
        raw: inputs arrive as serialised CDR bytes (the recorder).
        node_kwargs: passed to ``rclpy.node.Node`` (``context``, ``parameter_overrides``).
    """

    def __init__(self, name: str, inputs=(), *, untracked=(), outputs=None,
                 participant: bool = True, leader: bool = False, raw: bool = False,
                 **node_kwargs):
        super().__init__(name, **node_kwargs)
        self.types = rclpy_types()
        self.declare_parameter('lockstep', True)
        self.lockstep = bool(self.get_parameter('lockstep').value)
        self.participant = participant
        self._raw = raw
        self.steady = Clock(clock_type=ClockType.STEADY_TIME)
        self.t_s = 0.0
        self.stopped = False
        self._status = ('ok', 'starting', {})
        self._pubs = {}
        names = ([t.name for t in tp.topics_published_by(name)] if outputs is None
                 else list(outputs))
        for topic in names + [tp.DIAGNOSTICS, tp.LOCKSTEP_ACK]:
            if topic not in self._pubs:
                t = tp.BY_NAME[topic]
                self._pubs[topic] = self.create_publisher(message_class(t.type), topic,
                                                          qos_for(t))
        self._subs = {}
        self.set_inputs(inputs, untracked)
        self._tick_sub = None
        if leader:
            t = tp.BY_NAME[tp.LOCKSTEP_TICK]
            self._pubs[t.name] = self.create_publisher(message_class(t.type), t.name, qos_for(t))
        else:
            self._tick_sub = self.create_subscription(
                message_class(tp.BY_NAME[tp.LOCKSTEP_TICK].type), tp.LOCKSTEP_TICK,
                self._on_tick, qos_for(tp.BY_NAME[tp.LOCKSTEP_TICK]))
        self.create_timer(HEARTBEAT_PERIOD_S, self._heartbeat, clock=self.steady)
        if self.participant and self.lockstep:
            self._ready_timer = self.create_timer(READY_PERIOD_S, self._announce_ready,
                                                  clock=self.steady)

    def set_inputs(self, inputs, untracked=()) -> None:
        """Subscribe to the topics ``step`` consumes (replacing any earlier choice; for a
        node whose inputs depend on its parameters, before the first tick)."""
        for sub in self._subs.values():
            self.destroy_subscription(sub)
        self._subs = {}
        published = self.follower.published if hasattr(self, 'follower') else {}
        self.follower = Follower(self.get_name(), tuple(inputs) + tuple(untracked),
                                 published=published, untracked=tuple(untracked))
        self.untracked = frozenset(untracked)
        for topic in self.follower.inputs:
            t = tp.BY_NAME[topic]
            self._subs[topic] = self.create_subscription(
                message_class(t.type), topic, self._input_callback(topic), qos_for(t),
                raw=self._raw)

    # ------------------------------------------------------------------ publishing

    def publish(self, topic: str, msg) -> None:
        self._pubs[topic].publish(msg)
        self.follower.on_publish(topic)

    def set_status(self, level: str, message: str, **values) -> None:
        """The node's standing health, sent with every heartbeat."""
        self._status = (level, message, values)

    def report(self, level: str, message: str, **values) -> None:
        """An event on /diagnostics now (and in the node's log)."""
        # rclpy wants one severity per call site
        if level == 'ok':
            self.get_logger().info(message)
        elif level == 'error':
            self.get_logger().error(message)
        else:
            self.get_logger().warning(message)
        status = gm.diagnostic_status(self.types, level, self.get_name(), message,
                                      dict(values, t_s=f'{self.t_s:.3f}'))
        self.publish(tp.DIAGNOSTICS, gm.diagnostic_array_msg(self.types, self.t_s, [status]))

    def _heartbeat(self) -> None:
        level, message, values = self._status
        status = gm.diagnostic_status(self.types, level, self.get_name(), message,
                                      dict(values, t_s=f'{self.t_s:.3f}', heartbeat='1'))
        self.publish(tp.DIAGNOSTICS, gm.diagnostic_array_msg(self.types, self.t_s, [status]))

    # ------------------------------------------------------------------ handshake

    def discovered(self) -> bool:
        """Every input topic has a matched publisher (untracked ones need none)."""
        return all(sub.get_publisher_count() > 0 for topic, sub in self._subs.items()
                   if topic not in self.untracked) and (
            self._tick_sub is None or self._tick_sub.get_publisher_count() > 0)

    def _announce_ready(self) -> None:
        if self.follower.last_step > READY_STEP or self.follower.tick is not None:
            self._ready_timer.cancel()
            return
        if self.discovered():
            self._ack(READY_STEP)

    def _ack(self, step: int) -> None:
        msg = gm.lockstep_ack_msg(self.types, self.get_name(), step, self.t_s,
                                  self.follower.published)
        self._pubs[tp.LOCKSTEP_ACK].publish(msg)

    def _input_callback(self, topic: str):
        def callback(msg):
            self.follower.on_message(topic, msg)
            self._try_run()
        return callback

    def _on_tick(self, msg) -> None:
        try:
            tick = gm.lockstep_tick_from_msg(msg)
        except ValueError as err:
            self.report('error', f'refused a lockstep tick: {err}')
            return
        self.follower.on_tick(tick)
        self._try_run()

    def _try_run(self) -> None:
        f = self.follower
        while f.tick is not None and (not self.lockstep or self._complete()):
            tick, batch = f.take(self.lockstep)
            self.t_s = tick.t_s
            try:
                self.step(tick, batch)
            except Exception as err:   # the node reports and keeps its data
                self.set_status('error', f'step {tick.step} failed: {err}')
                self.report('error', f'step {tick.step} at {tick.t_s:.3f} s failed: {err}',
                            trace=traceback.format_exc(limit=3))
            if self.lockstep and self.participant:
                self._ack(tick.step)

    def _complete(self) -> bool:
        missing = self.follower.missing()
        return not any(t not in self.untracked for t in missing)

    def step(self, tick: Tick, batch: dict) -> None:   # pragma: no cover - abstract
        raise NotImplementedError

    def on_shutdown(self) -> None:
        """Called once before the node is destroyed (close files, say goodbye)."""


def make_executor(context=None):
    """rclpy's EventsExecutor (callbacks dispatched without rebuilding a wait set: several
    times less overhead a message), or the SingleThreadedExecutor with
    ``AIRDROP_EXECUTOR=single``."""
    if os.environ.get('AIRDROP_EXECUTOR', 'events') == 'single':
        return SingleThreadedExecutor(context=context)
    from rclpy.experimental import EventsExecutor
    return EventsExecutor(context=context)


def run_node(node_class, args=None) -> int:
    """Start ``node_class`` and spin it until SIGINT / SIGTERM; 0 on a clean stop, 2 on
    a bad parameter (the error names it), 1 on any other failure."""
    argv = list(args if args is not None else sys.argv)
    own = argv[1:argv.index('--ros-args')] if '--ros-args' in argv else argv[1:]
    if '-h' in own or '--help' in own:
        module = sys.modules[node_class.__module__]
        print((module.__doc__ or node_class.__doc__ or node_class.__name__).strip())
        print('\nusage: ros2 run airdrop_gnc <node> --ros-args --params-file FILE [-p name:=value]')
        return 0
    rclpy.init(args=argv)
    node = None
    code = 0
    try:
        signal.signal(signal.SIGTERM, lambda *_: rclpy.try_shutdown())
        try:
            node = node_class()
        except (ParameterError, ValueError) as err:
            print(f'{node_class.__name__}: bad parameter: {err}', file=sys.stderr)
            return 2
        executor = make_executor()
        executor.add_node(node)
        profile = os.environ.get('AIRDROP_PROFILE_DIR')
        if profile:                         # a developer's switch: where the time goes
            import cProfile
            profiler = cProfile.Profile()
            profiler.enable()
        try:
            while rclpy.ok() and not node.stopped:
                executor.spin_once(timeout_sec=0.5)
        finally:
            if profile:
                profiler.disable()
                profiler.dump_stats(os.path.join(profile, f'{node.get_name()}.prof'))
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except Exception:
        traceback.print_exc()
        code = 1
    finally:
        if node is not None:
            node.on_shutdown()
            node.destroy_node()
        rclpy.try_shutdown()
    return code

