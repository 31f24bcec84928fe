"""player: plays a recorded bag onto the graph, with /clock, so navigation and guidance
can be re-run open loop against recorded sensors.

The player takes the dynamics' place as lockstep leader: step k publishes the messages
the recording took at step k (raw CDR, as recorded), then ``/clock`` and a tick that
counts them.  In lockstep (default) it waits for every node in ``participants`` to ack
each step, so a fresh navigation node gets exactly the batches the recorded one saw;
with ``lockstep:=false`` the ticks go out paced and nobody is waited for.

Parameters: ``path`` (the bag), ``topics`` (default the sensor topics), ``participants``
(lockstep: the nodes to wait for, default ``[navigation]``), ``rate`` (sim s per wall s;
0 = as fast as the participants go, needs lockstep), ``start_offset_s`` (skip this much
of the bag), ``loop`` (start over at the end; not in lockstep, where steps only go
forward), ``stale_after_s``.  The node exits when the bag is played (after the last
step's acks in lockstep).
"""

from __future__ import annotations

import time

from airdrop_gnc.graph import topics as tp
from airdrop_gnc.graph.lockstep import READY_STEP, Leader, Tick
from airdrop_gnc.nodes.base import GraphNode, message_class, qos_for, run_node
from airdrop_gnc.traces.errors import BagError, BagMissingTopicsError
from airdrop_gnc.traces.playlist import DEFAULT_PLAY_TOPICS, Playback, load_playlist
from airdrop_gnc.traces.reader import open_bag
from msg_adapters import graph_messages as gm

PUMP_PERIOD_S = 0.001
LINGER_S = 0.5        # wall time between the last step and the exit


class PlayerNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('player', outputs=[tp.CLOCK], participant=False, leader=True,
                         **node_kwargs)
        self.declare_parameter('path', '')
        self.declare_parameter('topics', list(DEFAULT_PLAY_TOPICS))
        self.declare_parameter('participants', ['navigation'])
        self.declare_parameter('rate', 0.0)
        self.declare_parameter('start_offset_s', 0.0)
        self.declare_parameter('loop', False)
        self.declare_parameter('stale_after_s', 3.0)
        g = lambda n: self.get_parameter(n).value   # noqa: E731
        path = str(g('path'))
        if not path:
            raise ValueError('path: the bag to play is required')
        rate, loop = float(g('rate')), bool(g('loop'))
        if not self.lockstep and rate <= 0.0:
            raise ValueError(f'rate must be > 0 without lockstep (nothing else paces the '
                             f'steps), got {rate}')
        if self.lockstep and loop:
            raise ValueError('loop: not in lockstep (the participants\' steps only go forward)')
        self.stale_after_s = float(g('stale_after_s'))
        topics = [t for t in g('topics') if t]
        try:
            with open_bag(path) as bag:
                for t in topics:
                    if t in bag.topics and t in tp.BY_NAME and \
                            bag.topics[t][0] != tp.BY_NAME[t].type:
                        raise ValueError(f'topics: {t} is {bag.topics[t][0]} in the bag, '
                                         f'{tp.BY_NAME[t].type} on the graph')
                unknown = [t for t in topics if t not in tp.BY_NAME]
                if unknown:
                    raise ValueError(f'topics: {unknown} are not graph topics')
                steps = load_playlist(bag, topics, float(g('start_offset_s')))
        except BagMissingTopicsError as err:
            raise ValueError(f'topics: {err}') from err
        except BagError as err:
            raise ValueError(f'path: {err}') from err
        self.playback = Playback(steps, rate=rate, loop=loop)
        for t in topics:
            self._pubs[t] = self.create_publisher(message_class(tp.BY_NAME[t].type), t,
                                                  qos_for(tp.BY_NAME[t]))
        self.leader = Leader(tuple(p for p in g('participants') if p))
        if self.lockstep and not self.leader.participants:
            raise ValueError('participants: lockstep needs at least one node to wait for')
        self.step_index = READY_STEP
        self.played_messages = 0
        self._done_at: float | None = None
        self.waiting_since = time.monotonic()
        ack = tp.BY_NAME[tp.LOCKSTEP_ACK]
        self.create_subscription(message_class(ack.type), ack.name, self._on_ack, qos_for(ack))
        self.create_timer(PUMP_PERIOD_S, self._pump, clock=self.steady)
        self.create_timer(0.5, self._watchdog, clock=self.steady)
        self.set_status('ok', f'{len(steps)} steps of {path} from {steps[0].t_s:.3f} s, '
                              f'waiting for {", ".join(self.leader.participants)}'
                        if self.lockstep else f'{len(steps)} steps of {path}')

    def step(self, tick, batch) -> None:   # the player has no inputs
        pass

    def _on_ack(self, msg) -> None:
        try:
            name, step, counts = gm.lockstep_ack_from_msg(msg)
        except ValueError as err:
            self.report('error', f'refused an ack: {err}')
            return
        if self.leader.on_ack(name, step, counts) and self.lockstep:
            self._pump()

    def _pump(self) -> None:
        while not self.stopped:
            if self.lockstep and self.leader.waiting_for(self.step_index):
                return
            if self.playback.finished and not self.playback.loop:
                self._finish()
                return
            loops = self.playback.loops
            step = self.playback.due(time.monotonic())
            if step is None:
                return
            if self.playback.loops != loops:
                self.report('ok', f'loop {self.playback.loops}: back to {step.t_s:.3f} s')
            self._play(step)
            if self.lockstep:
                return       # the acks call again

    def _play(self, step) -> None:
        self.waiting_since = time.monotonic()
        self.step_index += 1
        self.t_s = step.t_s
        for topic, raw in step.messages:
            self.publish(topic, raw)
        self.played_messages += len(step.messages)
        self.publish(tp.CLOCK, gm.clock_msg(self.types, step.t_s))
        tick = Tick(self.step_index, step.t_s, self.leader.totals(self.follower.published))
        self._pubs[tp.LOCKSTEP_TICK].publish(gm.lockstep_tick_msg(self.types, tick))
        if self.step_index % 100 == 0:
            self.set_status('ok', f'playing at {step.t_s:.2f} s',
                            step=str(self.step_index), messages=str(self.played_messages))

    def _finish(self) -> None:
        # linger before exiting: a reliable writer destroyed at once may not have
        # delivered its last samples to a listener that is no participant
        if self._done_at is None:
            self.set_status('ok', 'played')
            self.report('ok', 'playback finished', steps=str(self.step_index + 1),
                        messages=str(self.played_messages))
            self._done_at = time.monotonic() + LINGER_S
        elif time.monotonic() >= self._done_at:
            self.stopped = True

    def _watchdog(self) -> None:
        if not self.lockstep or self.stopped:
            return
        late = time.monotonic() - self.waiting_since
        if late > self.stale_after_s:
            for name in self.leader.waiting_for(self.step_index):
                self.report('stale', f'{name}: no ack of step {self.step_index} for '
                                     f'{late:.1f} s', node=name)
            self.waiting_since = time.monotonic()


def main(args=None) -> int:
    return run_node(PlayerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
