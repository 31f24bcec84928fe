"""recorder: every topic of the graph (or the ``topics`` given) into a rosbag2 bag.

Messages are written as the serialised bytes DDS delivered, stamped with the simulated
time of the tick that took them, through ``traces.writer.SegmentedBagWriter``: mcap by
default (``storage:=sqlite3`` on request), a segment closed every ``segment_s`` of bag
time, so a recorder killed with SIGKILL leaves a bag that opens and lacks at most the
open segment; SIGINT closes it whole.  In lockstep the recorder is a participant: the
graph does not advance until it has every message of the step.  An existing ``path``
is refused (exit 2), never overwritten.
"""

from __future__ import annotations

from airdrop_gnc.nodes.base import GraphNode, run_node
from airdrop_gnc.traces.writer import SegmentedBagWriter, topics_from_table

OPERATOR = '/ground/operator'


class RecorderNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('recorder', outputs=[], raw=True, **node_kwargs)
        self.declare_parameter('path', '')
        self.declare_parameter('storage', 'mcap')
        self.declare_parameter('segment_s', 1.0)
        self.declare_parameter('topics', [''])
        path = str(self.get_parameter('path').value)
        storage = str(self.get_parameter('storage').value)
        segment_s = float(self.get_parameter('segment_s').value)
        if not path:
            raise ValueError('path: the bag to write is required')
        if storage not in ('mcap', 'sqlite3'):
            raise ValueError(f'storage must be mcap or sqlite3, got {storage!r}')
        if not 0.0 < segment_s <= 60.0:
            raise ValueError(f'segment_s must be in (0, 60] s, got {segment_s}')
        table = topics_from_table([n for n in self.get_parameter('topics').value if n] or None)
        names = [n for n, _, _ in table]
        # in lockstep the graph waits for every subscribed topic: the whole table by
        # default, only the chosen ones when ``topics`` is given
        self.set_inputs([n for n in names if n != OPERATOR],
                        untracked=[OPERATOR] if OPERATOR in names else [])
        self.chosen = set(names)
        self.bag = SegmentedBagWriter(path, table, storage=storage, segment_s=segment_s).open()
        self.written = 0
        self.set_status('ok', f'recording {len(table)} topics into {path}')

    def step(self, tick, batch) -> None:
        t_ns = int(round(tick.t_s * 1e9))
        for topic in sorted(batch):
            if topic not in self.chosen:
                continue
            for raw in batch[topic]:
                self.bag.write(topic, t_ns, bytes(raw))
                self.written += 1
        if tick.step % 100 == 0:
            self.set_status('ok', f'{self.written} messages recorded', written=str(self.written))

    def on_shutdown(self) -> None:
        bag = getattr(self, 'bag', None)
        if bag is None:
            return
        # what arrived after the last tick (a topic with several publishers, e.g.
        # /diagnostics, may have delivered a later message before a counted one)
        t_ns = int(round(self.t_s * 1e9))
        for topic in sorted(self.follower.inbox):
            q = self.follower.inbox[topic]
            while q:
                raw = q.popleft()
                if topic in self.chosen:
                    bag.write(topic, t_ns, bytes(raw))
        bag.close()


def main(args=None) -> int:
    return run_node(RecorderNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
