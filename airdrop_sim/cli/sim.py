"""airdrop-sim: one whole drop, release to touchdown, in one process (no DDS)."""

from __future__ import annotations

import argparse
import sys

from airdrop_sim.cli.common import (add_dropsonde_argument, add_gnc_set_argument,
                                    gnc_config_with_sets, print_json, run, sets_suffix,
                                    with_dropsonde)
from airdrop_sim.model.presets import DEFAULT_PRESET, load_params
from airdrop_sim.scenario import load_scenario

DEFAULT_SCENARIO = 'steady_wind'


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog='airdrop-sim',
        description='Fly a whole drop: 9-DoF dynamics, sensors, navigation, guidance, '
                    'master controller and the emulated winches, each at its own rate, in '
                    'one process. Prints the landing summary.')
    ap.add_argument('--preset', default=DEFAULT_PRESET, help='preset name or YAML file')
    ap.add_argument('--scenario', default=DEFAULT_SCENARIO,
                    help='scenario name (calm, steady_wind, turbulent) or YAML file')
    ap.add_argument('--seed', type=int, default=0, help='seed of turbulence and sensor noise')
    ap.add_argument('--json', action='store_true', help='print the summary as JSON')
    ap.add_argument('--plot', metavar='FILE.png', help='plot the drop to this file')
    add_gnc_set_argument(ap)
    add_dropsonde_argument(ap)
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        if args.seed < 0:
            raise ValueError(f'--seed must be >= 0, got {args.seed}')
        from airdrop_sim.drop.run import run_drop
        params = load_params(args.preset)
        scenario = with_dropsonde(load_scenario(args.scenario), args.dropsonde)
        config, assignments = gnc_config_with_sets(params, scenario, args.gnc_set)

        def progress(t, h):
            if not args.json:
                print(f'  t = {t:6.1f} s, height {h:7.1f} m', file=sys.stderr)
        result = run_drop(params, scenario, args.seed, progress=progress, config=config)
        if args.json:
            print_json(result.summary)
        else:
            s = result.summary
            sets = sets_suffix(assignments)
            if args.dropsonde is not None:
                sets += f', dropsonde {args.dropsonde[0]:g},{args.dropsonde[1]:g}'
            print(f'{params.name} in {scenario.name}, seed {args.seed}{sets}')
            print(f'  miss                 {s["miss_m"]:.1f} m at ENU {s["landing_enu_m"][0]:.1f}, '
                  f'{s["landing_enu_m"][1]:.1f} m')
            if s['final_heading_to_wind_deg'] is not None:
                print(f'  final track vs wind  {s["final_heading_to_wind_deg"]:.1f} deg off into-wind')
            print(f'  touchdown            {s["touchdown_vertical_mps"]:.2f} m/s down, '
                  f'{s["touchdown_horizontal_mps"]:.2f} m/s over ground')
            print(f'  flight time          {s["flight_time_s"]:.1f} s (wall {s["wall_s"]:.1f} s)')
            for t_s, phase, reason in result.phases:       # with why it was entered
                print(f'  {t_s:7.2f} s  {phase:17s}  {reason}')
        if args.plot:
            from airdrop_sim.analysis.drop_plots import plot_drop
            plot_drop(result, scenario, args.plot)
            print(f'drop plot written to {args.plot}', file=sys.stderr)
    return run(body)


if __name__ == '__main__':
    sys.exit(main())
