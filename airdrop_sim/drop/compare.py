"""Did a change of guidance help?  Two seeded batches compared seed by seed.

A drop's miss is decided mostly by the turbulence its seed draws: snowflake in
`turbulent`, flown by four small variants of its guidance, kept a correlation of
0.81-0.89 between the misses of the same seed.  So the change seed by seed varies less
than either batch does, and its median, with the order-statistic (sign-test) interval
of ``stats.median_interval``, tells a change from chaos sooner than two medians do.

The batches are ``airdrop-batch --json`` dictionaries: ``scenario`` and ``drops``
(each with ``seed`` and ``miss_m``).  Misses in metres.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from airdrop_sim.drop.stats import median_interval

__all__ = ['SAME_WITHIN_M', 'check_comparable', 'compare_batches', 'describe', 'load_batch',
           'sign_test_p']

SAME_WITHIN_M = 1.0      # a seed whose miss moved less than this counts as unchanged


def load_batch(path) -> dict:
    """An ``airdrop-batch --json`` file, checked: its ``scenario``, and ``drops`` with a
    non-negative integer ``seed`` (each once) and a finite ``miss_m`` >= 0.  ValueError
    naming the file and the drop otherwise."""
    path = Path(path)
    try:
        batch = json.loads(path.read_text(encoding='utf-8'))
    except OSError as err:
        raise ValueError(f'{path}: cannot read the batch: {err.strerror}') from None
    except json.JSONDecodeError as err:
        raise ValueError(f'{path}: not an airdrop-batch --json file ({err})') from None
    if not isinstance(batch, dict) or not isinstance(batch.get('drops'), list) \
            or not isinstance(batch.get('scenario'), str):
        raise ValueError(f'{path}: not an airdrop-batch --json file (needs "scenario" '
                         f'and a list of "drops")')
    seen = set()
    for i, d in enumerate(batch['drops']):
        seed = d.get('seed') if isinstance(d, dict) else None
        miss = d.get('miss_m') if isinstance(d, dict) else None
        if not isinstance(seed, int) or isinstance(seed, bool) or seed < 0:
            raise ValueError(f'{path}: drop {i}: seed must be a non-negative integer, '
                             f'got {seed!r}')
        if seed in seen:
            raise ValueError(f'{path}: drop {i}: seed {seed} appears twice')
        seen.add(seed)
        if not isinstance(miss, (int, float)) or isinstance(miss, bool) \
                or not math.isfinite(miss) or miss < 0.0:
            raise ValueError(f'{path}: drop {i} (seed {seed}): miss_m must be a finite '
                             f'distance >= 0, got {miss!r}')
    return batch


def sign_test_p(better: int, moved: int) -> float:
    """Two-sided sign-test p-value: the chance that ``moved`` seeds, each as likely to
    get better as worse, split at least as unevenly as ``better`` against the rest
    (1.0 when nothing moved)."""
    if moved == 0:
        return 1.0
    k = min(better, moved - better)
    tail = sum(math.comb(moved, j) for j in range(k + 1)) * 0.5 ** moved
    return min(1.0, 2.0 * tail)


def check_comparable(baseline: dict, scenario_name: str, seeds) -> None:
    """Before flying: ValueError unless ``baseline`` flew ``scenario_name`` and shares at
    least one of ``seeds``."""
    if baseline['scenario'] != scenario_name:
        raise ValueError(f'the batches fly different scenarios: {scenario_name!r} '
                         f'against a baseline in {baseline["scenario"]!r}')
    if not {d['seed'] for d in baseline['drops']} & set(seeds):
        raise ValueError('the batches share no seed: nothing to compare')


def compare_batches(batch: dict, baseline: dict) -> dict:
    """``batch`` against ``baseline`` on the seeds both flew, in one scenario.

    Returns ``seeds`` (paired), ``median_change_m`` (median over seeds of this miss
    less the baseline's: negative is better) and ``median_change_ci95_m`` (its
    order-statistic interval, None under six seeds), ``better``, ``worse`` and
    ``same`` (seeds whose miss moved by ``SAME_WITHIN_M`` or less), ``sign_test_p``
    (``sign_test_p`` of the seeds that moved: a change that leaves most seeds alone
    shows there, not in the median), ``correlation``
    of the paired misses (None if either is constant), and both batches' medians on
    those seeds.  ValueError if the scenarios differ or no seed is shared."""
    check_comparable(baseline, batch['scenario'], [d['seed'] for d in batch['drops']])
    base = {d['seed']: float(d['miss_m']) for d in baseline['drops']}
    pairs = [(float(d['miss_m']), base[d['seed']]) for d in batch['drops']
             if d['seed'] in base]
    this, ref = (np.array(v) for v in zip(*pairs))
    change = this - ref
    ci = median_interval(change)
    moved = int(np.sum(np.abs(change) > SAME_WITHIN_M))
    better = int(np.sum(change < -SAME_WITHIN_M))
    corr = None
    if len(pairs) > 1 and np.std(this) > 0.0 and np.std(ref) > 0.0:
        corr = float(np.corrcoef(this, ref)[0, 1])
    return {'seeds': len(pairs),
            'median_change_m': float(np.median(change)),
            'median_change_ci95_m': None if ci is None else list(ci),
            'better': better,
            'worse': moved - better,
            'same': len(pairs) - moved,
            'sign_test_p': sign_test_p(better, moved),
            'correlation': corr,
            'median_m': float(np.median(this)), 'baseline_median_m': float(np.median(ref))}


def describe(cmp: dict) -> str:
    """One line for a person: the median change and its interval, then the sign test of
    the seeds that moved, each with its verdict."""
    ci = cmp['median_change_ci95_m']
    if ci is None:
        verdict = 'too few seeds for an interval'
    elif ci[1] < 0.0:
        verdict = 'better beyond chance'
    elif ci[0] > 0.0:
        verdict = 'worse beyond chance'
    else:
        verdict = 'not told apart from chance'
    span = '' if ci is None else f' (95 % interval {ci[0]:+.1f} to {ci[1]:+.1f} m)'
    moved = cmp['better'] + cmp['worse']
    p = cmp['sign_test_p']
    sign = (f'of the {moved} seeds that moved more than {SAME_WITHIN_M:g} m, '
            f'{cmp["better"]} went better and {cmp["worse"]} worse: sign test p '
            + (f'= {p:.3f}' if p >= 0.001 else '< 0.001')
            + (', beyond chance' if p < 0.05 else ', not beyond chance'))
    corr = '' if cmp['correlation'] is None else f', correlation {cmp["correlation"]:.2f}'
    return (f'against the baseline on {cmp["seeds"]} seeds: median change '
            f'{cmp["median_change_m"]:+.1f} m{span}: {verdict}; {sign}; median '
            f'{cmp["median_m"]:.1f} m against {cmp["baseline_median_m"]:.1f} m{corr}')
