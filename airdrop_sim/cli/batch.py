"""airdrop-batch: many seeded drops of one preset and scenario; accuracy statistics."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from airdrop_sim.cli.common import (add_dropsonde_argument, add_gnc_set_argument,
                                    gnc_config_with_sets, print_json, run, sets_suffix,
                                    with_dropsonde)
from airdrop_sim.model.presets import DEFAULT_PRESET, load_params
from airdrop_sim.scenario import load_scenario


def seed_range(text: str) -> list[int]:
    """'0-19' or '3,5,8' -> seeds."""
    try:
        if '-' in text:
            lo, hi = (int(v) for v in text.split('-', 1))
            seeds = list(range(lo, hi + 1))
        else:
            seeds = [int(v) for v in text.split(',') if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected seeds like 0-19 or 1,4,7, got {text!r}')
    if not seeds or min(seeds) < 0:
        raise argparse.ArgumentTypeError(f'seeds must be non-negative, got {text!r}')
    return seeds


def add_seeded_drop_arguments(ap: argparse.ArgumentParser) -> None:
    """--preset, --scenario, --seeds, --workers and --json: the options of every tool
    that flies one preset and scenario over many seeds."""
    ap.add_argument('--preset', default=DEFAULT_PRESET)
    ap.add_argument('--scenario', default='turbulent')
    ap.add_argument('--seeds', type=seed_range, default=list(range(20)),
                    help='seeds, e.g. 0-19 (default) or 1,4,7')
    ap.add_argument('--workers', type=int, default=None,
                    help='processes flying drops at once (default: one per CPU)')
    ap.add_argument('--json', action='store_true')


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog='airdrop-batch',
        description='Fly one preset and scenario for many seeds (turbulence and sensor '
                    'noise) and report the landing accuracy (median, p95, worst) and '
                    'navigation errors.')
    add_seeded_drop_arguments(ap)
    add_gnc_set_argument(ap)
    add_dropsonde_argument(ap)
    ap.add_argument('--plot', metavar='PNG', default=None,
                    help='also write the landing scatter and the floor to this PNG (an '
                         'existing file is refused before any drop is flown)')
    ap.add_argument('--against', metavar='BASE.json', default=None,
                    help='compare seed by seed with an earlier airdrop-batch --json output '
                         '(same scenario): the median change of the miss, its 95 %% '
                         'interval and a sign test of the seeds that moved; the file is '
                         'read before any drop is flown')
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        from airdrop_sim.drop.batch import fly_seeds
        from airdrop_sim.drop.stats import accuracy, final_approach_times, floor_medians
        from airdrop_sim.drop.batch_plot import refuse_existing, write_batch_plot
        params = load_params(args.preset)
        scenario = with_dropsonde(load_scenario(args.scenario), args.dropsonde)
        config, assignments = gnc_config_with_sets(params, scenario, args.gnc_set)
        if args.plot is not None:
            refuse_existing(args.plot)
        baseline = None
        if args.against is not None:
            from airdrop_sim.drop.compare import check_comparable, load_batch
            baseline = load_batch(args.against)
            check_comparable(baseline, scenario.name, args.seeds)

        def landed(d):        # progress on stderr as drops land (in landing order)
            print(f'seed {d["seed"]:3d}: miss {d["miss_m"]:6.1f} m, nav horizontal rms '
                  f'{d["navigation"]["horizontal_rms_m"]:.2f} m, wall {d["wall_s"]:.1f} s',
                  file=sys.stderr)
        drops = fly_seeds(params, scenario, args.seeds, workers=args.workers, on_drop=landed,
                          config=config)
        acc = accuracy([d['miss_m'] for d in drops])
        nav_keys = drops[0]['navigation'].keys()
        nav_mean = {k: float(np.mean([d['navigation'][k] for d in drops])) for k in nav_keys}
        wall = float(np.mean([d['wall_s'] for d in drops]))
        floor = floor_medians(drops)
        final = final_approach_times(drops)
        out = {'preset': params.name, 'scenario': scenario.name, 'gnc_set': assignments,
               'dropsonde': None if args.dropsonde is None else list(args.dropsonde),
               'accuracy': acc,
               'navigation_mean': nav_mean, 'wall_s_per_drop': wall,
               'floor_median_m': [{'horizon_s': h, 'median_m': m} for h, m in floor.items()],
               'final_approach_s': final,
               'drops': drops}
        if baseline is not None:
            from airdrop_sim.drop.compare import compare_batches
            out['against'] = dict(compare_batches(out, baseline), baseline=str(args.against))
        if args.plot is not None:
            target_enu = (scenario.target_ne_m[1], scenario.target_ne_m[0])
            png = write_batch_plot(out, target_enu, args.plot,
                                   wind_from_deg=scenario.wind.from_deg,
                                   wind_speed_mps=scenario.wind.speed_mps)
            print(f'plot: {png}', file=sys.stderr)
        if args.json:
            print_json(out)
        else:
            ci = acc['median_ci95_m']
            ci_text = ('' if ci is None else
                       f' (95 % interval of the median {ci[0]:.1f}-{ci[1]:.1f} m)')
            sets = sets_suffix(assignments)
            print(f'{params.name} in {scenario.name}{sets}, {acc["drops"]} drops: median '
                  f'{acc["median_m"]:.1f} m{ci_text}, p95 {acc["p95_m"]:.1f} m, worst '
                  f'{acc["worst_m"]:.1f} m; nav horizontal rms '
                  f'{nav_mean["horizontal_rms_m"]:.2f} m, heading rms '
                  f'{nav_mean["heading_rms_deg"]:.2f} deg; {wall:.1f} s wall per drop')
            print('floor, median miss left if guidance stopped correcting T s before '
                  'touchdown: ' + ', '.join(f'{h:g} s: {m:.1f} m' for h, m in floor.items()))
            if final is not None:
                print(f'final approach begun a median {final["median_s"]:.1f} s before '
                      f'touchdown ({final["min_s"]:.1f}-{final["max_s"]:.1f} s, '
                      f'{final["drops"]} of {len(drops)} drops)')
            if baseline is not None:
                from airdrop_sim.drop.compare import describe
                print(describe(out['against']))
    return run(body)


if __name__ == '__main__':
    sys.exit(main())
