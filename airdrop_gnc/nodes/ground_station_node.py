"""ground_station: the radio emulator and the ground monitoring software.

Forwards operator commands (``/ground/operator``, JSON) and its ``schedule`` to the
master controller over ``/ground/uplink`` with ``latency_s`` and a seeded
``loss_probability``, stamping each with the send time and a sequence number.  It also
watches every node's heartbeat on ``/diagnostics`` and reports a node silent for
``stale_after_s`` (wall time) as STALE.

``ground_station --send '{"kind": "new_target", "target_enu_m": [east, north]}'`` is
the operator's command line: it publishes one request, repeating it until the ground
station confirms it on ``/diagnostics``, and exits (0 taken, 2 refused, 1 unheard within
``--timeout`` seconds, default 10).  Kinds: new_target,
manual_turn (``turn_rate_enu_radps``, ``duration_s``), abort, resume_auto.
"""

from __future__ import annotations

import json
import os
import socket
import sys
import time
import uuid

import numpy as np

from airdrop_gnc.control.ground_command import GroundCommand
from airdrop_gnc.graph import topics as tp
from airdrop_gnc.graph.health import HealthMonitor
from airdrop_gnc.nodes.base import GraphNode, message_class, qos_for, run_node
from msg_adapters import graph_messages as gm

OPERATOR, UPLINK = '/ground/operator', '/ground/uplink'
MONITORED = ['dynamics', 'navigation', 'guidance', 'master_controller', 'actuator', 'winch']


class GroundStationNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('ground_station', untracked=(OPERATOR,), outputs=[UPLINK],
                         **node_kwargs)
        self.declare_parameter('latency_s', 0.3)
        self.declare_parameter('loss_probability', 0.0)
        self.declare_parameter('seed', 0)
        self.declare_parameter('schedule', [''])
        self.declare_parameter('monitored', MONITORED)
        self.declare_parameter('stale_after_s', 3.0)
        g = lambda n: self.get_parameter(n).value   # noqa: E731
        self.latency_s = float(g('latency_s'))
        self.loss = float(g('loss_probability'))
        if not 0.0 <= self.latency_s <= 60.0:
            raise ValueError(f'latency_s must be in [0, 60] s, got {self.latency_s}')
        if not 0.0 <= self.loss <= 1.0:
            raise ValueError(f'loss_probability must be in [0, 1], got {self.loss}')
        self.rng = np.random.default_rng(int(g('seed')))
        self.schedule = sorted((_scheduled(text) for text in g('schedule') if text),
                               key=lambda s: s[0])
        self.seq = 0
        self.in_flight: list[tuple[float, GroundCommand]] = []
        self._taken: set[str] = set()
        self.monitor = HealthMonitor(tuple(g('monitored')), float(g('stale_after_s')),
                                     time.monotonic(), startup_grace_s=30.0)
        diag = tp.BY_NAME[tp.DIAGNOSTICS]
        self.create_subscription(message_class(diag.type), tp.DIAGNOSTICS, self._on_diagnostics,
                                 qos_for(diag))
        self.create_timer(1.0, self._check_health, clock=self.steady)
        self._reported_stale: set[str] = set()
        self.set_status('ok', f'radio up: latency {self.latency_s} s, loss {self.loss}')

    def _send(self, t_s: float, kind: str, fields: dict) -> None:
        cmd = GroundCommand(kind=kind, sent_s=t_s, seq=self.seq, **fields)
        self.seq += 1
        if self.rng.random() < self.loss:
            self.report('warn', f'radio lost {kind} seq {cmd.seq}', seq=str(cmd.seq))
            return
        self.in_flight.append((t_s + self.latency_s, cmd))

    def step(self, tick, batch) -> None:
        for msg in batch[OPERATOR]:
            self._take_request(tick.t_s, msg.data)
        while self.schedule and self.schedule[0][0] <= tick.t_s + 1e-9:
            _, kind, fields = self.schedule.pop(0)
            self._send(tick.t_s, kind, fields)
        due = [c for at, c in self.in_flight if at <= tick.t_s + 1e-9]
        self.in_flight = [(at, c) for at, c in self.in_flight if at > tick.t_s + 1e-9]
        for cmd in due:
            self.publish(UPLINK, gm.string_msg(self.types, gm.ground_command_to_json(cmd)))

    def _take_request(self, t_s: float, text: str) -> None:
        """Send an operator request once per request_id, confirming every copy received
        on /diagnostics with that id (the sender repeats it until it hears one)."""
        try:
            kind, fields = gm.operator_request_from_json(text)
            rid = gm.operator_request_id(text)
        except ValueError as err:
            try:
                rid = gm.operator_request_id(text)
            except ValueError:
                rid = ''
            self.report('warn', f'refused operator request: {err}', request_id=rid)
            return
        if rid and rid in self._taken:
            self.report('ok', f'operator {kind} already taken', request_id=rid)
            return
        if rid:
            self._taken.add(rid)
        self._send(t_s, kind, fields)
        self.report('ok', f'operator {kind} sent at {t_s:.2f} s', request_id=rid)

    def _on_diagnostics(self, msg) -> None:
        now = time.monotonic()
        for status in msg.status:
            if any(kv.key == 'heartbeat' for kv in status.values):
                self.monitor.heard(status.name, now)
                self._reported_stale.discard(status.name)

    def _check_health(self) -> None:
        stale = self.monitor.stale(time.monotonic())
        if not stale:
            return
        statuses = [gm.diagnostic_status(self.types, 'stale', name,
                                         f'no heartbeat for {quiet:.1f} s',
                                         {'quiet_s': f'{quiet:.1f}'})
                    for name, quiet in sorted(stale.items())]
        self.publish(tp.DIAGNOSTICS, gm.diagnostic_array_msg(self.types, self.t_s, statuses))
        new = set(stale) - self._reported_stale
        if new:
            self.get_logger().warning(f'stale: {", ".join(sorted(new))}')
            self._reported_stale |= new


def _scheduled(text: str):
    """(at_s, kind, fields) of a schedule entry: JSON with "at_s" and an operator request."""
    try:
        d = json.loads(text)
        at = float(d.pop('at_s'))
    except (json.JSONDecodeError, KeyError, TypeError, ValueError, AttributeError) as err:
        raise ValueError(f'schedule entry {text!r}: needs JSON with "at_s" ({err})') from None
    kind, fields = gm.operator_request_from_json(json.dumps(d))
    return at, kind, fields


def send(text: str, timeout_s: float = 10.0, repeat_s: float = 0.5) -> int:
    """Publish one operator request until the ground station confirms it on /diagnostics.

    The request gets a ``request_id`` and is repeated every ``repeat_s`` until the
    confirmation with that id arrives, so a ground station (or any other listener) that
    matches late does not lose it; the station takes each id once.  0 when taken, 2 when
    refused, 1 when no ground station confirmed it within ``timeout_s``.
    """
    import rclpy
    from rclpy.node import Node
    try:
        request = json.loads(text)
        gm.operator_request_from_json(text)
    except (ValueError, json.JSONDecodeError) as err:
        print(f'ground_station --send: {err}', file=sys.stderr)
        return 2
    if not request.get('request_id'):
        request['request_id'] = f'{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:8]}'
    rid, text = request['request_id'], json.dumps(request)
    rclpy.init()
    try:
        node = Node('ground_operator')
        topic, diag = tp.BY_NAME[OPERATOR], tp.BY_NAME[tp.DIAGNOSTICS]
        pub = node.create_publisher(message_class(topic.type), OPERATOR, qos_for(topic))
        replies = []
        node.create_subscription(
            message_class(diag.type), tp.DIAGNOSTICS,
            lambda m: replies.extend(s for s in m.status
                                     if any(kv.key == 'request_id' and kv.value == rid
                                            for kv in s.values)),
            qos_for(diag))
        msg = gm.string_msg(_types(), text)
        end, next_send = time.monotonic() + timeout_s, 0.0
        while not replies:
            now = time.monotonic()
            if now > end:
                print(f'ground_station --send: no ground station confirmed request {rid} '
                      f'within {timeout_s:.0f} s', file=sys.stderr)
                return 1
            if now >= next_send and pub.get_subscription_count() > 0:
                pub.publish(msg)
                next_send = now + repeat_s
            rclpy.spin_once(node, timeout_sec=0.02)
        reply = replies[0]
        if gm.diagnostic_level(reply) != 'ok':
            print(f'ground_station --send: {reply.message}', file=sys.stderr)
            return 2
        print(f'{reply.name}: {reply.message} (request {rid})')
        return 0
    finally:
        rclpy.try_shutdown()


def _types():
    from msg_adapters.messages import rclpy_types
    return rclpy_types()


def main(args=None) -> int:
    argv = list(sys.argv if args is None else args)
    if '--send' in argv:
        i = argv.index('--send')
        if i + 1 >= len(argv):
            print('ground_station --send needs a JSON request', file=sys.stderr)
            return 2
        timeout_s = 10.0
        if '--timeout' in argv:
            j = argv.index('--timeout')
            try:
                timeout_s = float(argv[j + 1])
                if not 0.0 < timeout_s < 3600.0:
                    raise ValueError(timeout_s)
            except (IndexError, ValueError):
                print('ground_station --timeout needs seconds in (0, 3600)', file=sys.stderr)
                return 2
        return send(argv[i + 1], timeout_s)
    return run_node(GroundStationNode, argv)


if __name__ == '__main__':
    raise SystemExit(main())
