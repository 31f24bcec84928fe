"""Re-run navigation (and guidance) open loop against a recorded drop: the player leads
fresh nodes through the bag's steps in lockstep and a recorder takes their outputs.

Free of rclpy: the nodes are processes (the executables ``ros2 run`` starts), each with
its params file, as in ``airdrop-graph``.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from airdrop_gnc.graph import topics as tp
from airdrop_gnc.graph.processes import NodeProcess, graph_environment, stop_all

__all__ = ['REPLAYABLE', 'replay_topics', 'replay_bag']

# what each re-run node consumes (inputs it does not get from another re-run node are
# played from the bag)
REPLAYABLE = {
    'navigation': ('/sensors/imu', '/sensors/gnss/fix', '/sensors/gnss/vel', '/sensors/baro',
                   '/sensors/mag'),
    'guidance': ('/nav/odom', '/nav/wind', '/nav/air_data', '/master/mission'),
}


def replay_topics(nodes) -> tuple[list[str], list[str]]:
    """(topics the player plays, topics the recorder takes) for re-running ``nodes``."""
    nodes = list(dict.fromkeys(nodes))
    unknown = [n for n in nodes if n not in REPLAYABLE]
    if unknown or not nodes:
        raise ValueError(f'nodes: can re-run {sorted(REPLAYABLE)}, got {nodes}')
    produced = [t.name for n in nodes for t in tp.topics_published_by(n)]
    played = [t for n in nodes for t in REPLAYABLE[n] if t not in produced]
    return list(dict.fromkeys(played)), produced + [tp.CLOCK]


def replay_bag(bag, out, *, node_parameters: dict, nodes=('navigation',),
               start_offset_s: float = 0.0, run_dir=None, domain_id: int | None = None,
               timeout_s: float = 1800.0, progress=None) -> Path:
    """Play ``bag`` into fresh ``nodes`` (parameters from ``node_parameters``, as
    `graph.config.node_parameters` gives them) and record what they publish into the
    new bag ``out``; returns ``out``.  Raises ValueError for an existing ``out`` and
    RuntimeError, with the node's log tail, when a node dies or time runs out."""
    from airdrop_gnc.graph.config import write_params_files
    out = Path(out).resolve()
    if out.exists():
        raise ValueError(f'{out}: exists; a bag is never overwritten')
    played, recorded = replay_topics(nodes)
    nodes = list(dict.fromkeys(nodes))
    parameters = {n: dict(node_parameters[n], lockstep=True, use_sim_time=True) for n in nodes}
    parameters['recorder'] = {'lockstep': True, 'use_sim_time': True, 'path': str(out),
                              'topics': recorded}
    parameters['player'] = {'lockstep': True, 'path': str(Path(bag).resolve()),
                            'topics': played, 'participants': nodes + ['recorder'],
                            'start_offset_s': float(start_offset_s)}
    run_dir = Path(run_dir or tempfile.mkdtemp(prefix='airdrop-replay-'))
    files = write_params_files(parameters, run_dir)
    env = graph_environment(domain_id)
    names = nodes + ['recorder', 'player']
    procs = [NodeProcess(n, files[n], env, run_dir / f'{n}.log') for n in names]
    player = procs[-1]
    try:
        end = time.monotonic() + timeout_s
        last = time.monotonic()
        while player.alive():
            time.sleep(0.1)
            dead = [p for p in procs[:-1] if not p.alive()]
            if dead:
                raise RuntimeError(f'node {dead[0].name} exited with '
                                   f'{dead[0].proc.returncode}:\n{dead[0].tail()}')
            if time.monotonic() > end:
                raise RuntimeError(f'the replay did not finish within {timeout_s} s wall; '
                                   f'logs in {run_dir}')
            if progress is not None and time.monotonic() - last > 5.0:
                last = time.monotonic()
                progress()
        if player.proc.returncode != 0:
            raise RuntimeError(f'player exited with {player.proc.returncode}:\n{player.tail()}')
    finally:
        codes = stop_all(procs)
    bad = {n: c for n, c in codes.items() if c not in (0, None)}
    if bad:
        raise RuntimeError(f'nodes exited with {bad}; logs in {run_dir}')
    return out
