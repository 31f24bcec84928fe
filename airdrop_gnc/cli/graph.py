"""airdrop-graph: the whole node graph, every node its own process over DDS, one drop.

Writes each node's params file, starts the nodes with the executables ``ros2 run``
starts, waits for touchdown, stops them with SIGINT and prints the ``airdrop-sim``
summary plus ``sim_s_per_wall_s`` and ``mode``.  DDS stays on this machine
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a random ``ROS_DOMAIN_ID``) unless the
environment says otherwise.
"""

from __future__ import annotations

import argparse
import sys

from airdrop_sim.cli.common import print_json, run

DEFAULT_SCENARIO = 'steady_wind'


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog='airdrop-graph', description=__doc__.splitlines()[0])
    ap.add_argument('--preset', default='gpdas', help='preset name or YAML file')
    ap.add_argument('--scenario', default=DEFAULT_SCENARIO, help='scenario name or YAML file')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--bag', metavar='DIR', help='record the drop into this (new) bag')
    ap.add_argument('--bag-storage', choices=('mcap', 'sqlite3'), default='mcap',
                    help='storage of --bag (default mcap)')
    ap.add_argument('--command', action='append', default=[], metavar='JSON',
                    help='a scheduled ground command, e.g. \'{"at_s": 60, "kind": '
                         '"new_target", "target_enu_m": [100, 50]}\' (repeatable)')
    ap.add_argument('--run-dir', metavar='DIR', help='params files and node logs (default: temp)')
    ap.add_argument('--timeout-s', type=float, default=3600.0, help='wall-time limit')
    ap.add_argument('--json', action='store_true', help='print the summary as JSON')
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        if args.seed < 0:
            raise ValueError(f'--seed must be >= 0, got {args.seed}')

        def progress(t_s):
            if not args.json:
                print(f'  sim time {t_s:7.1f} s', file=sys.stderr)
        from airdrop_gnc.nodes.graph_runner import run_graph
        s = run_graph(preset=args.preset, scenario_ref=args.scenario, seed=args.seed,
                      mode=args.mode, bag=args.bag, bag_storage=args.bag_storage,
                      commands=args.command,
                      run_dir=args.run_dir, timeout_s=args.timeout_s, progress=progress)
        if args.json:
            print_json(s)
        else:
            print(f'{args.preset} in {args.scenario}, seed {args.seed}, {s["mode"]}')
            print(f'  miss {s["miss_m"]:.1f} m at ENU {s["landing_enu_m"][0]:.1f}, '
                  f'{s["landing_enu_m"][1]:.1f} m; flight {s["flight_time_s"]:.1f} s, '
                  f'{s["sim_s_per_wall_s"]:.1f} sim s per wall s')
            for ph in s['phases']:
                print(f'  {ph["start_s"]:7.2f} s  {ph["name"]}')
    return run(body)


if __name__ == '__main__':
    raise SystemExit(main())
