"""Step-lateness statistics of a paced loop over its whole run, in constant memory and
constant time a step (the loop itself must not pay for its bookkeeping)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ['JitterStats']


class JitterStats:
    """Lateness of each step behind its deadline [ms], in bins of ``resolution_ms`` up
    to ``max_ms`` (later ones count in the last bin); ``missed`` counts steps later than
    ``deadline_ms`` (a whole step period)."""

    def __init__(self, deadline_ms: float, resolution_ms: float = 0.01, max_ms: float = 100.0):
        if not (deadline_ms > 0.0 and resolution_ms > 0.0 and max_ms > resolution_ms):
            raise ValueError(f'JitterStats: need deadline_ms > 0 and 0 < resolution_ms < '
                             f'max_ms, got {deadline_ms}, {resolution_ms}, {max_ms}')
        self.deadline_ms = deadline_ms
        self.resolution_ms = resolution_ms
        self._bins = np.zeros(int(math.ceil(max_ms / resolution_ms)) + 1, dtype=np.int64)
        self.count = 0
        self.missed = 0
        self.max_ms = 0.0

    def add(self, late_ms: float) -> None:
        late_ms = max(0.0, late_ms)      # early wake-ups count as on time
        self._bins[min(int(late_ms / self.resolution_ms), len(self._bins) - 1)] += 1
        self.count += 1
        self.max_ms = max(self.max_ms, late_ms)
        if late_ms > self.deadline_ms:
            self.missed += 1

    def percentile_ms(self, q: float) -> float:
        """The ``q``-th percentile (0-100) of the lateness, to the bin's upper edge; NaN
        before the first step."""
        if self.count == 0:
            return math.nan
        rank = max(1, math.ceil(q / 100.0 * self.count))
        k = int(np.searchsorted(np.cumsum(self._bins), rank))
        return (k + 1) * self.resolution_ms if k < len(self._bins) - 1 else self.max_ms
