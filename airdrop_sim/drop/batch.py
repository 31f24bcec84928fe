"""A seeded batch of drops, flown in parallel worker processes.

Each drop is deterministic for its seed, so the batch gives the same figures however
many workers fly it.  Workers are spawned, not forked: the caller may hold threads
(a DDS participant in a test process) that a fork would copy in an undefined state.
A worker whose batch process dies (killed, not interrupted) stops within a second
instead of flying on, orphaned, to the end of its drops.
"""

from __future__ import annotations

import multiprocessing
import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import TYPE_CHECKING, Callable, Optional, Sequence

from airdrop_sim.model.params import ModelParams
from airdrop_sim.scenario import Scenario

if TYPE_CHECKING:           # the GNC modules load in the worker that flies, not on import
    from airdrop_sim.drop.gnc_setup import GncConfig

__all__ = ['fly_seeds', 'default_workers']


PARENT_POLL_S = 0.5


def _exit_with_parent(parent_pid: int) -> None:
    """Worker initializer: a daemon thread that ends this process once ``parent_pid`` is
    no longer its parent (the batch process died and the worker was re-parented)."""
    def watch():
        while os.getppid() == parent_pid:
            time.sleep(PARENT_POLL_S)
        os._exit(1)
    threading.Thread(target=watch, name='exit-with-parent', daemon=True).start()


def default_workers() -> int:
    """One worker per CPU this process may use."""
    return max(1, len(os.sched_getaffinity(0)))


def _fly(params: ModelParams, scenario: Scenario, seed: int,
         config: Optional[GncConfig] = None) -> dict:
    from airdrop_sim.drop.run import run_drop
    from airdrop_sim.drop.floor import uncorrected_miss_ne_m
    from airdrop_sim.drop.stats import navigation_errors
    r = run_drop(params, scenario, seed, config=config)
    floor = [{'horizon_s': h, 'miss_ne_m': list(ne)}
             for h, ne in uncorrected_miss_ne_m(r.record).items()]
    return {'seed': seed, **r.summary, 'navigation': navigation_errors(r.record),
            'uncorrected_miss': floor}


def fly_seeds(params: ModelParams, scenario: Scenario, seeds: Sequence[int], *,
              workers: Optional[int] = None,
              on_drop: Optional[Callable[[dict], None]] = None,
              config: Optional[GncConfig] = None) -> list[dict]:
    """Fly ``scenario`` once per seed; one dict per drop in the order of ``seeds``: the
    ``airdrop-sim`` summary plus ``seed``, ``navigation`` (``navigation_errors``) and
    ``uncorrected_miss`` (``floor.uncorrected_miss_ne_m``: a list of ``horizon_s``,
    ``miss_ne_m``).

    ``workers``: processes (default ``default_workers()``; 1 flies here, in this
    process).  ``on_drop`` is called with each drop as it lands (in landing order).
    ``config``: the GNC configuration every drop flies (default: ``drop_setup``'s).
    """
    seeds = list(seeds)
    if not seeds:
        raise ValueError('seeds must not be empty')
    n = default_workers() if workers is None else int(workers)
    if n < 1:
        raise ValueError(f'workers must be >= 1, got {workers!r}')
    if n == 1 or len(seeds) == 1:
        drops = []
        for seed in seeds:
            drops.append(_fly(params, scenario, seed, config))
            if on_drop is not None:
                on_drop(drops[-1])
        return drops
    drops: list = [None] * len(seeds)
    context = multiprocessing.get_context('spawn')
    with ProcessPoolExecutor(max_workers=min(n, len(seeds)), mp_context=context,
                             initializer=_exit_with_parent,
                             initargs=(os.getpid(),)) as pool:
        futures = {pool.submit(_fly, params, scenario, seed, config): i
                   for i, seed in enumerate(seeds)}
        for future in as_completed(futures):
            drops[futures[future]] = future.result()
            if on_drop is not None:
                on_drop(drops[futures[future]])
    return drops
