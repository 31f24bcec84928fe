"""airdrop-forecast-floor: what a better forecast of the turbulence could give a
guidance: on seeded drops, the miss left uncorrected over the last T s by the best
forecast from three knowledges, beside the one the 5-s low-pass leaves."""

from __future__ import annotations

import argparse
import sys

import numpy as np

from airdrop_sim.cli.batch import add_seeded_drop_arguments
from airdrop_sim.cli.common import print_json, run
from airdrop_sim.model.presets import load_params
from airdrop_sim.scenario import load_scenario


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog='airdrop-forecast-floor',
        description='Fly seeded drops and report, per horizon T, the median miss a drop '
                    'aimed perfectly T s before touchdown and never corrected after would '
                    'keep, for forecasts that know nothing of the turbulence, its value at '
                    'the payload, or the whole field (airdrop_sim/drop/forecast_floor.py), '
                    'beside the 5-s low-pass floor of airdrop-batch.')
    add_seeded_drop_arguments(ap)
    ap.add_argument('--draws', type=int, default=400,
                    help='Monte Carlo draws per drop and horizon (>= 20; default 400)')
    ap.add_argument('--plot', metavar='PNG', default=None,
                    help='also write the medians against T to this PNG (an existing file '
                         'is refused before any drop is flown)')
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        from airdrop_sim.drop.batch import default_workers
        from airdrop_sim.drop.batch_plot import refuse_existing
        from airdrop_sim.drop.forecast_batch import (
            ROWS, fly_forecast_floor, forecast_floor_table)
        params = load_params(args.preset)
        scenario = load_scenario(args.scenario)
        if args.plot is not None:
            refuse_existing(args.plot)

        def landed(d):
            print(f'seed {d["seed"]:3d}: miss {d["miss_m"]:6.1f} m', file=sys.stderr)
        drops = fly_forecast_floor(params, scenario, args.seeds, draws=args.draws,
                                   workers=args.workers or default_workers(),
                                   on_drop=landed)
        table = forecast_floor_table(drops)
        flown = float(np.median([d['miss_m'] for d in drops]))
        if args.plot is not None:
            from airdrop_sim.drop.forecast_plot import write_forecast_floor_plot
            png = write_forecast_floor_plot(
                table, flown, f'{params.name} in {scenario.name}, {len(drops)} drops: '
                f'the miss left uncorrected over the last T', args.plot)
            print(f'plot: {png}', file=sys.stderr)
        if args.json:
            print_json({'preset': params.name, 'scenario': scenario.name,
                        'seeds': args.seeds, 'draws': args.draws,
                        'flown_median_m': flown,
                        'rows': {row: [{'horizon_s': h, **cell} for h, cell in cells.items()]
                                 for row, cells in table.items()}})
            return
        print(f'{params.name} in {scenario.name}, {len(drops)} drops: flown median '
              f'{flown:.1f} m.  Median / p95 of the miss left uncorrected over the last '
              f'T s, and the share within 25 m:')
        horizons = sorted({h for cells in table.values() for h in cells})
        print(f'{"forecast":14s}' + ''.join(f'{f"T = {h:g} s":>21s}' for h in horizons))
        for row in ROWS:
            cells = [table[row].get(h) for h in horizons]
            print(f'{row:14s}' + ''.join(
                f'{"-":>21s}' if c is None else
                f'{c["median_m"]:>6.0f} /{c["p95_m"]:4.0f} m, {c["within"]:4.0%}'.rjust(21)
                for c in cells))
    return run(body)


if __name__ == '__main__':
    sys.exit(main())
