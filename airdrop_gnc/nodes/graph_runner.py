"""Run one drop on the node graph as processes over DDS (rclpy side of airdrop-graph).

Writes each node's params file, starts the nodes with the executables ``ros2 run``
starts, listens for touchdown, stops them with SIGINT and returns the summary.
"""

from __future__ import annotations

import json
import sys
import tempfile
import time
from pathlib import Path

__all__ = ['run_graph']


def run_graph(*, preset: str, scenario_ref: str, seed: int = 0, mode: str = 'lockstep',
              bag: str | None = None, bag_storage: str = 'mcap', more_bags=(),
              commands=(), run_dir: Path | None = None, timeout_s: float = 3600.0,
              domain_id: int | None = None, progress=None, on_clock=None) -> dict:
    """Run one drop on the process graph; returns the summary (raises RuntimeError with
    the failing node's log tail when the graph does not land).

    ``bag`` records the drop (``bag_storage`` mcap or sqlite3); ``more_bags`` are further
    (path, storage) recordings of the same drop, one more recorder each.  ``on_clock``
    is called with (the `GraphWatcher`, {node name: NodeProcess}) after each spin of the
    watcher (a test's hook: kill a node at a given sim time).
    """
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
    bags = ([(bag, bag_storage)] if bag else []) + [tuple(b) for b in more_bags]
    recorders = [f'recorder_{k + 1}' if k else 'recorder' for k in range(len(bags))]
    names = list(NODES) + recorders
    participants = [n for n in names if n != 'dynamics']
    parameters = node_parameters(preset=preset, scenario_ref=scenario_ref, params=params,
                                 scenario=scenario, config=config, seed=seed,
                                 lockstep=(mode == 'lockstep'), participants=participants,
                                 schedule=[json.loads(c) for c in commands])
    for name, (path, storage) in zip(recorders, bags):
        if Path(path).exists():
            raise ValueError(f'--bag {path}: exists; a bag is never overwritten')
        parameters[name] = {'lockstep': mode == 'lockstep', 'use_sim_time': True,
                            'path': str(Path(path).resolve()), 'storage': storage}
    run_dir = Path(run_dir or tempfile.mkdtemp(prefix='airdrop-graph-'))
    files = write_params_files(parameters, run_dir)
    env = graph_environment(domain_id)
    rclpy.init(domain_id=int(env['ROS_DOMAIN_ID']))
    procs = []
    try:
        watcher = GraphWatcher()
        procs = [NodeProcess(n, files[n], env, run_dir / f'{n}.log',
                             program='recorder' if n in recorders else None) for n in names]
        end = time.monotonic() + timeout_s
        last_report = time.monotonic()
        while watcher.touchdown is None:
            rclpy.spin_once(watcher, timeout_sec=0.2)
            if on_clock is not None:
                on_clock(watcher, {p.name: p for p in procs})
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
