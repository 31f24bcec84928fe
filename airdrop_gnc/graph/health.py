"""Which nodes have gone quiet: heartbeats by wall time, pure bookkeeping."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ['HealthMonitor']


@dataclass
class HealthMonitor:
    """Tracks the last heartbeat (wall time, seconds) of each expected node.

    A node is stale when nothing was heard from it for ``stale_after_s``; a node never
    heard from counts from the monitor's start plus ``startup_grace_s`` (a node process
    takes seconds to import and discover its peers).
    """

    expected: tuple[str, ...]
    stale_after_s: float
    started_s: float
    last_seen_s: dict = field(default_factory=dict)
    startup_grace_s: float = 0.0

    def heard(self, node: str, now_s: float) -> None:
        self.last_seen_s[node] = now_s

    def stale(self, now_s: float) -> dict:
        """node -> seconds since it was last heard, for every stale node."""
        out = {}
        for n in self.expected:
            quiet = now_s - self.last_seen_s.get(n, self.started_s + self.startup_grace_s)
            if quiet > self.stale_after_s:
                out[n] = quiet
        return out
