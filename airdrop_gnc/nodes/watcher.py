"""A listener for tools: touchdown, phase changes and progress from the graph's topics."""

from __future__ import annotations

import time

from rclpy.node import Node

from airdrop_gnc.graph import topics as tp
from airdrop_gnc.nodes.base import message_class, qos_for
from msg_adapters import graph_messages as gm

__all__ = ['GraphWatcher']


class GraphWatcher(Node):
    """Collects the dynamics' touchdown status, guidance phase changes, stale reports."""

    def __init__(self, **node_kwargs):
        super().__init__('airdrop_graph_watcher', **node_kwargs)
        self.touchdown: dict | None = None
        self.phases: list[tuple[float, str]] = []
        self.stale: dict = {}
        self.errors: list[str] = []
        self.status: dict = {}          # node -> values of its latest heartbeat
        self.t_s = 0.0
        self.first_clock_wall: float | None = None
        self.touchdown_wall: float | None = None
        for topic, cb in ((tp.DIAGNOSTICS, self._on_diag), (tp.CLOCK, self._on_clock)):
            t = tp.BY_NAME[topic]
            self.create_subscription(message_class(t.type), topic, cb, qos_for(t))

    def _on_clock(self, msg) -> None:
        if self.first_clock_wall is None:
            self.first_clock_wall = time.monotonic()
        self.t_s = gm.clock_from_msg(msg)

    def _on_diag(self, msg) -> None:
        for s in msg.status:
            values = {kv.key: kv.value for kv in s.values}
            level = gm.diagnostic_level(s)
            if 'heartbeat' in values:
                self.status[s.name] = values
            if s.name == 'dynamics' and s.message == 'touchdown' and self.touchdown is None:
                self.touchdown = values
                self.touchdown_wall = time.monotonic()
            elif s.name == 'guidance' and 'phase' in values and 'phase_start_s' in values:
                entry = (float(values['phase_start_s']), values['phase'])
                if entry not in self.phases:
                    self.phases.append(entry)
            if level == 'stale':
                self.stale[values.get('node', s.name)] = s.message
            elif level == 'error':
                self.errors.append(f'{s.name}: {s.message}')
