"""airdrop-graph: the whole node graph, every node its own process over DDS, one drop.

Writes each node's params file, starts the nodes with the executables ``ros2 run``
starts, waits for touchdown, stops them with SIGINT and prints the ``airdrop-sim``
summary plus ``sim_s_per_wall_s`` and ``mode``.  DDS stays on this machine
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, a random ``ROS_DOMAIN_ID``) unless the
environment says otherwise.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

from airdrop_sim.cli.common import print_json, run

DEFAULT_SCENARIO = 'steady_wind'


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog='airdrop-graph', description=__doc__.splitlines()[0])
    ap.add_argument('--preset', default='gpdas', help='preset name or YAML file')
    ap.add_argument('--scenario', default=DEFAULT_SCENARIO, help='scenario name or YAML file')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--bag', metavar='DIR', help='record the drop into this (new) bag')
    ap.add_argument('--command', action='append', default=[], metavar='JSON',
                    help='a scheduled ground command, e.g. \'{"at_s": 60, "kind": '
                         '"new_target", "target_enu_m": [100, 50]}\' (repeatable)')
    ap.add_argument('--run-dir', metavar='DIR', help='params files and node logs (default: temp)')
    ap.add_argument('--timeout-s', type=float, default=3600.0, help='wall-time limit')
    ap.add_argument('--json', action='store_true', help='print the summary as JSON')
    return ap


def run_graph(*, preset: str, scenario_ref: str, seed: int = 0, mode: str = 'lockstep',
              bag: str | None = None, commands=(), run_dir: Path | None = None,
              timeout_s: float = 3600.0, domain_id: int | None = None,
              progress=None) -> dict:
    """Run one drop on the process graph; returns the summary (raises RuntimeError with
    the failing node's log tail when the graph does not land)."""
    import rclpy

    from airdrop_gnc.graph.config import NODES, node_parameters, write_params_files
    from airdrop_gnc.graph.processes import NodeProcess, graph_environment, stop_all
    from airdrop_gnc.nodes.watcher import GraphWatcher
    from airdrop_sim.drop.run import drop_setup
    from airdrop_sim.model.presets import load_params
    from airdrop_sim.scenario import load_scenario

    params = load_params(preset)
    scenario = load_scenario(scenario_ref)
    config = drop_setup(params, scenario)
    names = list(NODES) + (['recorder'] if bag else [])
    participants = [n for n in names if n != 'dynamics']
    parameters = node_parameters(preset=preset, scenario_ref=scenario_ref, params=params,
                                 scenario=scenario, config=config, seed=seed,
                                 lockstep=(mode == 'lockstep'), participants=participants,
                                 schedule=[json.loads(c) for c in commands])
    if bag:
        if Path(bag).exists():
            raise ValueError(f'--bag {bag}: exists; a bag is never overwritten')
        parameters['recorder'] = {'lockstep': mode == 'lockstep', 'use_sim_time': True,
                                  'path': str(Path(bag).resolve())}
    run_dir = Path(run_dir or tempfile.mkdtemp(prefix='airdrop-graph-'))
    files = write_params_files(parameters, run_dir)
    env = graph_environment(domain_id)
    rclpy.init(domain_id=int(env['ROS_DOMAIN_ID']))
    procs = []
    try:
        watcher = GraphWatcher()
        procs = [NodeProcess(n, files[n], env, run_dir / f'{n}.log') for n in names]
        end = time.monotonic() + timeout_s
        last_report = time.monotonic()
        while watcher.touchdown is None:
            rclpy.spin_once(watcher, timeout_sec=0.2)
            dead = [p for p in procs if not p.alive()]
            if dead:
                raise RuntimeError(f'node {dead[0].name} exited with {dead[0].proc.returncode}:\n'
                                   f'{dead[0].tail()}')
            if time.monotonic() > end:
                raise RuntimeError(f'no touchdown within {timeout_s} s wall (sim time '
                                   f'{watcher.t_s:.1f} s); logs in {run_dir}')
            if progress is not None and time.monotonic() - last_report > 5.0:
                last_report = time.monotonic()
                progress(watcher.t_s)
        t_end = time.monotonic() + 1.0
        while time.monotonic() < t_end:           # the last phase reports
            rclpy.spin_once(watcher, timeout_sec=0.1)
        td = watcher.touchdown
        wall = watcher.touchdown_wall - (watcher.first_clock_wall or watcher.touchdown_wall)
        flight = float(td['touchdown_s'])
        summary = {
            'miss_m': float(td['miss_m']),
            'landing_enu_m': [float(td['landing_east_m']), float(td['landing_north_m'])],
            'final_heading_to_wind_deg': (None if td['final_heading_to_wind_deg'] == 'None'
                                          else float(td['final_heading_to_wind_deg'])),
            'touchdown_vertical_mps': float(td['touchdown_vertical_mps']),
            'touchdown_horizontal_mps': float(td['touchdown_horizontal_mps']),
            'flight_time_s': flight,
            'phases': [{'name': n, 'start_s': t} for t, n in sorted(watcher.phases)],
            'wall_s': wall,
            'sim_s_per_wall_s': flight / wall if wall > 0 else None,
            'mode': mode,
        }
        for key in ('jitter_p50_ms', 'jitter_p99_ms', 'missed_deadlines'):
            if key in td:
                summary[f'realtime_{key}'] = float(td[key])
        watcher.destroy_node()
        return summary
    finally:
        codes = stop_all(procs)
        bad = {n: c for n, c in codes.items() if c not in (0, None)}
        if bad:
            print(f'airdrop-graph: nodes exited with {bad}; logs in {run_dir}', file=sys.stderr)
        rclpy.try_shutdown()


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        if args.seed < 0:
            raise ValueError(f'--seed must be >= 0, got {args.seed}')

        def progress(t_s):
            if not args.json:
                print(f'  sim time {t_s:7.1f} s', file=sys.stderr)
        s = run_graph(preset=args.preset, scenario_ref=args.scenario, seed=args.seed,
                      mode=args.mode, bag=args.bag, commands=args.command,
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
