"""Figures of the node graph for airdrop-bench --graph: lockstep speed, real-time jitter,
DDS hop latency.  Each starts real processes on a private domain id."""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import yaml

__all__ = ['measure_graph', 'REALTIME_PRIORITY']

# the HIL set-up: the dynamics' pacing thread under SCHED_FIFO (refused: normal priority)
REALTIME_PRIORITY = 50


def _realtime_jitter(env: dict, seconds: float, tick_s: float, priority: int = 0) -> dict:
    """The dynamics alone in real time at ``tick_s`` (physics at the same step), its
    frames published every 10 ms, spread over the following steps (the publish delay is
    the longest a message waited for its turn)."""
    import rclpy

    from airdrop_gnc.graph.processes import NodeProcess, stop_all
    from airdrop_gnc.nodes.watcher import GraphWatcher
    from airdrop_sim.model.presets import load_params
    from airdrop_sim.params_io import to_mapping
    run_dir = Path(tempfile.mkdtemp(prefix='airdrop-bench-'))
    preset = to_mapping(load_params('gpdas'))
    preset['integration']['step_s'] = tick_s
    (run_dir / 'preset.yaml').write_text(yaml.safe_dump(preset))
    params = {'dynamics': {'ros__parameters': {
        'preset': str(run_dir / 'preset.yaml'), 'scenario': 'steady_wind', 'tick_s': tick_s,
        'lockstep': False, 'wait_for_inputs': False, 'use_sim_time': False,
        'publish_period_s': 0.01, 'realtime_priority': priority}}}
    (run_dir / 'dynamics.yaml').write_text(yaml.safe_dump(params))
    rclpy.init(domain_id=int(env['ROS_DOMAIN_ID']))
    proc = NodeProcess('dynamics', run_dir / 'dynamics.yaml', env, run_dir / 'dynamics.log')
    try:
        watcher = GraphWatcher()
        end = time.monotonic() + seconds + 30.0
        start = None
        while time.monotonic() < end:
            rclpy.spin_once(watcher, timeout_sec=0.1)
            if start is None and watcher.t_s > 0.0:
                start = time.monotonic()
            if start is not None and time.monotonic() - start > seconds:
                break
        status = watcher.status.get('dynamics', {})
        return {'realtime_step_jitter_p50_ms': float(status.get('jitter_p50_ms', 'nan')),
                'realtime_step_jitter_p99_ms': float(status.get('jitter_p99_ms', 'nan')),
                'realtime_missed_deadlines': int(status.get('missed_deadlines', -1)),
                'realtime_publish_delay_max_ms': float(status.get('publish_delay_max_ms',
                                                                  'nan')),
                'realtime_step_ms': tick_s * 1e3,
                'realtime_sim_s': watcher.t_s}
    finally:
        stop_all([proc])
        rclpy.try_shutdown()


def measure_graph(progress=None) -> dict:
    from airdrop_gnc.nodes.graph_runner import run_graph
    from airdrop_gnc.nodes.hop_latency import measure_hop_latency_us
    from airdrop_gnc.graph.processes import graph_environment
    out = {}
    env = graph_environment()
    if progress:
        progress('DDS hop latency')
    p50, p99 = measure_hop_latency_us(env)
    out.update(dds_hop_latency_p50_us=p50, dds_hop_latency_p99_us=p99)
    if progress:
        progress(f'real time, 1 kHz step, 20 s, SCHED_FIFO priority {REALTIME_PRIORITY}')
    out.update(_realtime_jitter(env, 20.0, 0.001, REALTIME_PRIORITY))
    if progress:
        progress('real time, 1 kHz step, 20 s, normal scheduling')
    out.update({k.replace('realtime_', 'realtime_normal_priority_'): v
                for k, v in _realtime_jitter(env, 20.0, 0.001, 0).items()
                if 'jitter' in k or 'missed' in k})
    if progress:
        progress('lockstep graph, short_hop drop')
    s = run_graph(preset='snowflake', scenario_ref='short_hop', seed=0, mode='lockstep',
                  domain_id=int(env['ROS_DOMAIN_ID']), timeout_s=900)
    out['lockstep_sim_s_per_wall_s'] = s['sim_s_per_wall_s']
    out['lockstep_flight_s'] = s['flight_time_s']
    return out
