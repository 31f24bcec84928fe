"""Where the wall time of a one-process drop goes, stage by stage (figures, not pass/fail).

The loop is the very ``OneProcessLoop`` that ``run_drop`` flies; each stage's tick call
is wrapped in a ``perf_counter`` pair, so the landing is the one ``airdrop-sim`` prints
and the wrappers add well under a microsecond a call.
"""

from __future__ import annotations

import math
import time
from typing import Callable, Optional

from airdrop_sim.drop.loop import OneProcessLoop
from airdrop_sim.drop.run import default_tick_s, drop_setup
from airdrop_sim.model.params import ModelParams
from airdrop_sim.scenario import Scenario

__all__ = ['STAGE_CALLS', 'time_drop']

# stage attribute of the loop -> the method its tick calls
STAGE_CALLS = {'dynamics': 'advance', 'navigation': 'on_tick', 'guidance': 'on_tick',
               'master': 'on_tick', 'actuator': 'on_tick', 'winch': 'on_tick'}


def _timed(fn, totals: dict, name: str):
    clock = time.perf_counter

    def call(*args, **kwargs):
        t0 = clock()
        try:
            return fn(*args, **kwargs)
        finally:
            totals[name] += clock() - t0
    return call


def time_drop(params: ModelParams, scenario: Scenario, seed: int = 0,
              progress: Optional[Callable[[float, float], None]] = None) -> dict:
    """Fly ``scenario`` once without recording and time each stage.

    Returns ``flight_time_s`` [s], ``wall_s`` (the ticks only, not the setup),
    ``setup_s`` (vehicle figures and GNC configuration), ``sim_s_per_wall_s``,
    ``tick_us`` (mean wall time of one tick), ``stage_s`` and ``stage_share`` (per
    stage; ``loop`` is the wiring between them), ``landing_enu_m`` (east, north
    [m], as ``airdrop-sim`` gives it) and ``miss_m``.
    """
    t0 = time.perf_counter()
    cfg = drop_setup(params, scenario)
    loop = OneProcessLoop(params, scenario, seed, cfg, default_tick_s(params.integration.step_s))
    setup_s = time.perf_counter() - t0
    totals = dict.fromkeys(STAGE_CALLS, 0.0)
    for stage, method in STAGE_CALLS.items():
        obj = getattr(loop, stage)
        setattr(obj, method, _timed(getattr(obj, method), totals, stage))
    n_max = int(scenario.max_duration_s / loop.dynamics.tick_s)
    t1 = time.perf_counter()
    for k in range(n_max + 1):
        report = loop.tick()
        if report.frame.touchdown_s is not None:
            break
        if progress is not None and k % 2000 == 0:
            progress(report.frame.t_s, loop.dynamics.height_m)
    else:
        raise RuntimeError(f'no touchdown within max_duration_s = {scenario.max_duration_s} s')
    wall = time.perf_counter() - t1
    ticks = k + 1
    totals['loop'] = max(0.0, wall - sum(totals.values()))
    pos = report.frame.truth.position_ned_m
    flight = float(report.frame.touchdown_s)
    return {
        'preset': params.name,
        'scenario': scenario.name,
        'seed': seed,
        'flight_time_s': flight,
        'ticks': ticks,
        'setup_s': setup_s,
        'wall_s': wall,
        'sim_s_per_wall_s': flight / wall,
        'tick_us': wall / ticks * 1e6,
        'stage_s': totals,
        'stage_share': {k: v / wall for k, v in totals.items()},
        'landing_enu_m': [float(pos[1]), float(pos[0])],
        'miss_m': float(math.hypot(pos[0] - scenario.target_ne_m[0],
                                   pos[1] - scenario.target_ne_m[1])),
    }
