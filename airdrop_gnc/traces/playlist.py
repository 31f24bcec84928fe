"""What the player plays: a bag cut into the lockstep steps that recorded it, and the
pacing of those steps on the wall clock.  Free of rclpy.

The recorder stamps every message with the simulated time of the step that consumed it,
so the messages of one bag stamp are exactly one step's inputs.  Playing them back a
step at a time, each followed by a tick that counts them, gives a fresh node the very
batches the recorded one saw.  The steps are the ``/clock`` stamps when the bag has
``/clock`` (one a tick, so steps without any selected message are kept), else the
distinct stamps of the selected topics.
"""

from __future__ import annotations

from dataclasses import dataclass

from airdrop_gnc.graph import topics as tp
from airdrop_gnc.traces.errors import BagMissingTopicsError

__all__ = ['PlayStep', 'load_playlist', 'Playback', 'DEFAULT_PLAY_TOPICS', 'NOT_PLAYABLE']

DEFAULT_PLAY_TOPICS = ('/sensors/imu', '/sensors/gnss/fix', '/sensors/gnss/vel',
                       '/sensors/baro', '/sensors/mag')
# the player publishes the clock and the handshake itself
NOT_PLAYABLE = (tp.CLOCK,) + tuple(tp.HANDSHAKE)


@dataclass(frozen=True)
class PlayStep:
    """One recorded step: its bag stamp [ns, sim time] and its messages (topic, CDR bytes)
    in recorded order."""

    t_ns: int
    messages: tuple[tuple[str, bytes], ...]

    @property
    def t_s(self) -> float:
        return self.t_ns / 1e9


def load_playlist(bag, topics=DEFAULT_PLAY_TOPICS, start_offset_s: float = 0.0
                  ) -> list[PlayStep]:
    """The steps of ``bag`` (an open `traces.reader.Bag`) from ``start_offset_s`` after its
    first step on, carrying the messages of ``topics``.

    Raises ValueError for a topic the player cannot play or a negative offset,
    `BagMissingTopicsError` for selected topics the bag lacks, and ValueError when the
    offset leaves nothing to play.
    """
    topics = list(dict.fromkeys(topics))
    if not topics:
        raise ValueError('topics: no topic selected to play')
    refused = [t for t in topics if t in NOT_PLAYABLE]
    if refused:
        raise ValueError(f'topics: {refused} cannot be played (the player publishes /clock '
                         f'and the lockstep handshake itself)')
    if not start_offset_s >= 0.0:
        raise ValueError(f'start_offset_s must be >= 0 s, got {start_offset_s}')
    missing = [t for t in topics if t not in bag.topics]
    if missing:
        raise BagMissingTopicsError(bag.path, missing, 'selected for playback')
    by_stamp: dict[int, list[tuple[str, bytes]]] = {}
    for topic, t_ns, raw in bag.raw_messages(topics):
        by_stamp.setdefault(t_ns, []).append((topic, bytes(raw)))
    stamps = set(by_stamp)
    if tp.CLOCK in bag.topics:
        stamps |= {t for _, t, _ in bag.raw_messages(tp.CLOCK)}
    if not stamps:
        raise BagMissingTopicsError(bag.path, topics, 'no messages on them')
    first = min(stamps)
    start_ns = first + int(round(start_offset_s * 1e9))
    steps = [PlayStep(t, tuple(by_stamp.get(t, ()))) for t in sorted(stamps) if t >= start_ns]
    if not steps:
        raise ValueError(f'start_offset_s {start_offset_s} s is past the end of the bag '
                         f'({(max(stamps) - first) / 1e9:.3f} s long)')
    return steps


class Playback:
    """Which step is due: the steps in order, paced at ``rate`` x sim time on the wall
    clock (``rate`` 0: as soon as asked), restarting from the first with ``loop``.

    ``due(now_s)`` returns the next step once its wall time has come, else None; a
    player behind its schedule gets the late steps one call after another (none is
    skipped).  Wall times are on any monotonic clock [s].
    """

    def __init__(self, steps: list[PlayStep], rate: float = 0.0, loop: bool = False):
        if not steps:
            raise ValueError('nothing to play')
        if not rate >= 0.0 or rate == float('inf'):
            raise ValueError(f'rate must be a finite factor >= 0 (0: as fast as possible), '
                             f'got {rate}')
        self.steps = steps
        self.rate = float(rate)
        self.loop = bool(loop)
        self.index = 0
        self.loops = 0
        self._wall0: float | None = None

    @property
    def finished(self) -> bool:
        return self.index >= len(self.steps)

    def due(self, now_s: float) -> PlayStep | None:
        if self.finished:
            if not self.loop:
                return None
            self.index, self.loops, self._wall0 = 0, self.loops + 1, None
        step = self.steps[self.index]
        if self._wall0 is None:
            self._wall0 = now_s
        if self.rate > 0.0:
            at = self._wall0 + (step.t_ns - self.steps[0].t_ns) / 1e9 / self.rate
            if now_s < at:
                return None
        self.index += 1
        return step
