"""Seeded drops scored against the forecast floor (`forecast_floor`): each drop is flown
in a worker, and only its miss, its 5-s low-pass floor (`floor`) and the forecast
floor's draws come back (not the record)."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor, as_completed
from typing import Callable, Optional, Sequence

import numpy as np

from airdrop_sim.drop.forecast_floor import KNOWLEDGES
from airdrop_sim.model.params import ModelParams
from airdrop_sim.scenario import Scenario

__all__ = ['FORECAST_HORIZONS_S', 'fly_forecast_floor', 'forecast_floor_table']

FORECAST_HORIZONS_S = (5.0, 8.0, 10.0, 12.0, 15.0, 20.0)
ROWS = ('persistence',) + KNOWLEDGES     # persistence: the 5-s low-pass of `floor`


def _fly(params: ModelParams, scenario: Scenario, seed: int, horizons_s, draws: int) -> dict:
    from airdrop_sim.drop.floor import uncorrected_miss_ne_m
    from airdrop_sim.drop.forecast_floor import drop_forecast_floor
    from airdrop_sim.drop.release import release_trim, wind_params
    from airdrop_sim.drop.run import run_drop
    from airdrop_sim.model.simulate import Plant
    r = run_drop(params, scenario, seed)
    plant = Plant.build(params, ground_altitude_m=scenario.drop_zone.ground_altitude_m)
    turbulence = wind_params(scenario, release_trim(plant, scenario).airspeed_mps,
                             seed).turbulence
    rows = drop_forecast_floor(r.record, turbulence, scenario.wind.from_deg, horizons_s,
                               draws, np.random.default_rng([seed, draws]))
    rows['persistence'] = {h: np.array([np.hypot(*ne)]) for h, ne in
                           uncorrected_miss_ne_m(r.record, horizons_s).items()}
    return {'seed': seed, 'miss_m': r.summary['miss_m'], 'rows': rows}


def fly_forecast_floor(params: ModelParams, scenario: Scenario, seeds: Sequence[int], *,
                       horizons_s=FORECAST_HORIZONS_S, draws: int = 400, workers: int = 1,
                       on_drop: Optional[Callable[[dict], None]] = None) -> list[dict]:
    """Fly ``scenario`` once per seed; one dict per drop, in the order of ``seeds``:
    ``seed``, ``miss_m`` and ``rows`` (per row of `ROWS`, per horizon: radial misses
    [m]; the persistence row has the one the drop met).  ``workers`` > 1 flies in
    spawned processes; ``on_drop`` is called as each drop lands."""
    seeds = list(seeds)
    if not seeds:
        raise ValueError('seeds must not be empty')
    if draws < 20:
        raise ValueError(f'draws must be >= 20, got {draws!r}')
    if workers <= 1:
        drops = []
        for s in seeds:
            drops.append(_fly(params, scenario, s, horizons_s, draws))
            if on_drop:
                on_drop(drops[-1])
        return drops
    by_seed = {}
    ctx = multiprocessing.get_context('spawn')
    with ProcessPoolExecutor(workers, mp_context=ctx) as pool:
        futures = [pool.submit(_fly, params, scenario, s, horizons_s, draws) for s in seeds]
        for f in as_completed(futures):
            d = f.result()
            by_seed[d['seed']] = d
            if on_drop:
                on_drop(d)
    return [by_seed[s] for s in seeds]


def forecast_floor_table(drops: list[dict], within_m: float = 25.0
                         ) -> dict[str, dict[float, dict[str, float]]]:
    """Per row and horizon, over the pooled misses of ``drops``: ``median_m``, ``p95_m``
    and ``within`` (the share within ``within_m``)."""
    table: dict[str, dict[float, dict[str, float]]] = {}
    for row in ROWS:
        table[row] = {}
        horizons = sorted({h for d in drops for h in d['rows'][row]})
        for h in horizons:
            x = np.concatenate([d['rows'][row][h] for d in drops if h in d['rows'][row]])
            table[row][h] = {'median_m': float(np.median(x)),
                             'p95_m': float(np.percentile(x, 95)),
                             'within': float(np.mean(x <= within_m))}
    return table
