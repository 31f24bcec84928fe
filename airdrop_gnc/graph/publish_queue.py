"""Publications spread over the slack of a paced loop, in order, none dropped.

The real-time dynamics steps the physics every tick (1 ms) and publishes a frame, with
every sensor sample of the last ticks, every ``publish_period_s``.  Published in one go, a
frame's half a dozen messages cost more than a tick's slack and the next step starts
late.  Instead the loop puts the frame's messages here and, after each step, sends from
the head of the queue while the next deadline leaves room for one more, so a frame goes
out over the following ticks.  The messages carry their sample stamps, so a message a few
ticks late is no error; a late step is.

One FIFO for all topics: nothing overtakes (within a topic or across topics, so a frame's
``/clock`` and lockstep tick still follow its samples) and nothing is dropped.  A message
is built when it is sent (``build()``), so its cost falls in the slack too.  A message
waiting longer than ``max_delay_s`` is sent whatever the budget: the queue cannot grow
without bound when the slack is too small, and a message's delay stays bounded.
``flush()`` sends everything (touchdown, shutdown).

Plain Python, no rclpy: ``send(topic, msg)`` does the publishing and ``clock()`` tells the
time [s], so tests drive it with a fake clock.
"""

from __future__ import annotations

import time
from collections import deque
from typing import Any, Callable

__all__ = ['PublishQueue']


class PublishQueue:
    """FIFO of pending publications, sent within a time budget.

    Args:
        send: ``send(topic, msg)`` publishes one message.
        clock: monotonic time [s].
        max_delay_s: a message queued this long is sent even past the budget [s].
        first_cost_s: the cost assumed for a topic not sent yet [s].
        history: how many recent send costs of a topic its estimate looks at (the
            estimate is their 90th percentile: a send that fits on most ticks is not
            enough, yet one preempted send should not hold the topic back).
    """

    def __init__(self, send: Callable[[str, Any], None],
                 clock: Callable[[], float] = time.monotonic, *, max_delay_s: float = 0.02,
                 first_cost_s: float = 0.5e-3, history: int = 32):
        if max_delay_s < 0.0 or first_cost_s < 0.0 or history < 1:
            raise ValueError(f'PublishQueue: max_delay_s {max_delay_s} and first_cost_s '
                             f'{first_cost_s} must be >= 0, history {history} >= 1')
        self._send = send
        self._clock = clock
        self.max_delay_s = max_delay_s
        self.first_cost_s = first_cost_s
        self._history = history
        self._pending: deque = deque()        # (topic, build, queued_at_s)
        self._costs: dict[str, deque] = {}
        self.sent = 0
        self.max_delay_seen_s = 0.0           # longest wait of a sent message [s]
        self.max_pending = 0

    def __len__(self) -> int:
        return len(self._pending)

    def put(self, topic: str, build: Callable[[], Any]) -> None:
        """Queue one message; ``build()`` makes it when it is sent."""
        self._pending.append((topic, build, self._clock()))
        self.max_pending = max(self.max_pending, len(self._pending))

    def cost_s(self, topic: str) -> float:
        """The expected cost of sending one message on ``topic`` [s]."""
        costs = self._costs.get(topic)
        if not costs:
            return self.first_cost_s
        return sorted(costs)[int(0.9 * (len(costs) - 1))]

    def drain(self, until_s: float) -> int:
        """Send from the head while each send is expected to end by ``until_s`` (clock
        time), and any message overdue; returns how many were sent."""
        n = 0
        while self._pending:
            topic, _, queued_at = self._pending[0]
            now = self._clock()
            if now + self.cost_s(topic) > until_s and now - queued_at < self.max_delay_s:
                break
            self._send_head(now)
            n += 1
        return n

    def flush(self) -> int:
        """Send everything pending; returns how many."""
        n = 0
        while self._pending:
            self._send_head(self._clock())
            n += 1
        return n

    def _send_head(self, now: float) -> None:
        topic, build, queued_at = self._pending[0]
        self._send(topic, build())
        # taken off only once sent: a send that raises leaves the message at the head
        self._pending.popleft()
        end = self._clock()
        self._costs.setdefault(topic, deque(maxlen=self._history)).append(end - now)
        self.max_delay_seen_s = max(self.max_delay_seen_s, now - queued_at)
        self.sent += 1
