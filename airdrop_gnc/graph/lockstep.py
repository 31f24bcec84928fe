"""The lockstep handshake, as bookkeeping free of rclpy.

Why: rclpy timers on sim time drop missed ticks, and DDS keeps order per writer and
topic only, so neither a fast ``/clock`` nor "wait for every node's ack" makes a run
repeatable: a node may see the tick before a message another node published before
acking.  So the handshake carries message counts:

* every node counts what it publishes, per topic, and puts the totals in its ack;
* the leader (the dynamics) issues step k only when every participant acked step k-1
  and its own inputs have arrived; the tick message says, per topic, how many messages
  exist so far (the participants' acked totals plus the leader's own);
* a participant runs step k once each of its input topics has delivered that many, and
  takes exactly that many, so a message published during step k is never seen before
  step k + 1, however the transport interleaves.

No callback waits: a participant that is not complete yet simply returns and is tried
again on the next message.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

__all__ = ['Tick', 'Follower', 'Leader', 'READY_STEP']

READY_STEP = -1   # the step a participant acks before the first tick: "discovered, ready"


@dataclass(frozen=True)
class Tick:
    step: int
    t_s: float
    counts: dict      # topic -> total messages published before this step


@dataclass
class Follower:
    """One participant's inboxes and counters.

    ``inputs`` are the topics its step consumes.  Messages are queued per topic as they
    arrive; ``take`` hands over exactly the ones the tick accounts for.  ``untracked``
    inputs (a subset of ``inputs``, published by non-participants, so no tick counts
    them) are never waited for and hand over everything that has arrived.
    """

    name: str
    inputs: tuple[str, ...]
    published: dict = field(default_factory=dict)
    consumed: dict = field(default_factory=dict)
    inbox: dict = field(default_factory=dict)
    tick: Tick | None = None
    last_step: int = READY_STEP
    untracked: tuple[str, ...] = ()

    def __post_init__(self):
        for t in self.inputs:
            self.inbox.setdefault(t, deque())
            self.consumed.setdefault(t, 0)

    def on_message(self, topic: str, msg) -> None:
        self.inbox[topic].append(msg)

    def on_publish(self, topic: str) -> None:
        self.published[topic] = self.published.get(topic, 0) + 1

    def on_tick(self, tick: Tick) -> None:
        """Remember a tick; an old or repeated one is ignored."""
        if tick.step > self.last_step and (self.tick is None or tick.step > self.tick.step):
            self.tick = tick

    def missing(self) -> dict:
        """Topic -> messages still to arrive for the pending tick (empty: complete)."""
        if self.tick is None:
            return {}
        out = {}
        for t in self.inputs:
            if t in self.untracked:
                continue
            need = self.tick.counts.get(t, 0) - self.consumed[t] - len(self.inbox[t])
            if need > 0:
                out[t] = need
        return out

    def ready(self) -> bool:
        return self.tick is not None and not self.missing()

    def take(self, lockstep: bool = True) -> tuple[Tick, dict]:
        """The pending tick and, per input topic, its messages in arrival order.

        In lockstep, exactly the messages the tick counts; otherwise (real time)
        everything that has arrived.
        """
        tick = self.tick
        batch = {}
        for t in self.inputs:
            q = self.inbox[t]
            n = ((tick.counts.get(t, 0) - self.consumed[t])
                 if lockstep and t not in self.untracked else len(q))
            n = max(0, min(n, len(q)))
            batch[t] = [q.popleft() for _ in range(n)]
            self.consumed[t] += n
        self.tick = None
        self.last_step = tick.step
        return tick, batch


@dataclass
class Leader:
    """The dynamics' view: who must ack, what they acked."""

    participants: tuple[str, ...]
    acked_step: dict = field(default_factory=dict)
    acked_counts: dict = field(default_factory=dict)

    def on_ack(self, name: str, step: int, counts: dict) -> bool:
        """Record an ack; False if the name is not a participant (ignored)."""
        if name not in self.participants:
            return False
        if step >= self.acked_step.get(name, READY_STEP - 1):
            self.acked_step[name] = step
            self.acked_counts[name] = dict(counts)
        return True

    def waiting_for(self, step: int) -> tuple[str, ...]:
        """Participants that have not acked ``step`` yet."""
        return tuple(p for p in self.participants
                     if self.acked_step.get(p, READY_STEP - 1) < step)

    def totals(self, own: dict) -> dict:
        """Per topic: the leader's own published count plus every participant's acked one."""
        out = dict(own)
        for counts in self.acked_counts.values():
            for topic, n in counts.items():
                out[topic] = out.get(topic, 0) + n
        return out
