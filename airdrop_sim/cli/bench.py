"""airdrop-bench: speed of the 9-DoF simulation (figures, not pass/fail)."""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.cli.common import print_json, run
from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.accelerate import NUMPY, compiled
from airdrop_sim.model.presets import DEFAULT_PRESET, load_params
from airdrop_sim.model.simulate import Plant, simulate


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog='airdrop-bench',
        description='Simulated seconds per wall second of a 600 s open-loop glide of the '
                    'default preset at its default step (one core), and the cost of one '
                    'right-hand-side evaluation.')
    ap.add_argument('--preset', default=DEFAULT_PRESET)
    ap.add_argument('--duration-s', type=float, default=600.0)
    ap.add_argument('--json', action='store_true')
    ap.add_argument('--graph', action='store_true',
                    help='also time the node graph: lockstep speed, real-time jitter at a '
                         '1 kHz step, DDS hop latency (starts processes, ~2 minutes)')
    ap.add_argument('--drop', metavar='SCENARIO',
                    help='also fly one closed-loop drop of SCENARIO (name or YAML) with '
                         'the preset in one process and time it stage by stage')
    ap.add_argument('--seed', type=int, default=0, help='seed of the --drop drop')
    return ap


def _rhs_us(kernel, plant, x, n) -> float:
    xdot = np.empty(st.STATE_SIZE)
    aux = np.empty(pk.AUX_SIZE)
    u = np.array([0.1, 0.2])
    env = plant.env(0.0, x)
    kernel.rhs_into(x, u, env, plant.packed, xdot, aux)          # compile / warm
    t0 = time.perf_counter()
    for _ in range(n):
        kernel.rhs_into(x, u, env, plant.packed, xdot, aux)
    return (time.perf_counter() - t0) / n * 1e6


def measure(preset: str, duration_s: float, progress=None) -> dict:
    params = load_params(preset)
    plant = Plant.build(params)
    trim = trim_glide(plant, 3000.0)
    x0 = trim.state
    simulate(plant, x0, 1.0)                                     # compile / warm
    t0 = time.perf_counter()
    traj = simulate(plant, x0, duration_s, controls=(0.0, 0.1), record_every=100,
                    progress=progress)
    wall = time.perf_counter() - t0
    steps = round(duration_s / plant.step_s)
    kernel = compiled() or NUMPY
    env = plant.env(0.0, x0)
    u = np.array([0.0, 0.1])
    kernel.rk4_steps(x0, u, env, plant.packed, plant.step_s, 10)
    t1 = time.perf_counter()
    kernel.rk4_steps(x0, u, env, plant.packed, plant.step_s, steps)
    kernel_only = time.perf_counter() - t1
    return {
        'preset': params.name,
        'step_s': plant.step_s,
        'compiled': compiled() is not None,
        'sim_s_per_wall_s': duration_s / wall,
        'rhs_eval_us': _rhs_us(kernel, plant, x0, 20000),
        'rhs_eval_numpy_us': _rhs_us(NUMPY, plant, x0, 300),
        'step_wall_us': wall / steps * 1e6,
        'kernel_only_step_us': kernel_only / steps * 1e6,
        'kernel_only_sim_s_per_wall_s': duration_s / kernel_only,
        'height_lost_m': float(traj.x[-1, st.JOINT_POSITION_NED_AT + 2] - x0[2]),
    }


def _drop_progress(t_s: float, height_m: float) -> None:
    print(f'  drop: t {t_s:.0f} s, height {height_m:.0f} m', file=sys.stderr)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        def progress(t):
            if int(t) % 100 == 0:
                print(f'  simulated {t:.0f} s', file=sys.stderr)
        result = measure(args.preset, args.duration_s, None if args.json else progress)
        if args.drop:
            from airdrop_sim.drop.bench import time_drop
            from airdrop_sim.scenario import load_scenario
            scenario = load_scenario(args.drop)
            drop = time_drop(load_params(args.preset), scenario, args.seed,
                             None if args.json else _drop_progress)
            result.update({f'drop_{k}': v for k, v in drop.items()
                           if k not in ('preset', 'stage_s', 'stage_share')})
            result.update({f'drop_share_{k}': v for k, v in drop['stage_share'].items()})
        if args.graph:
            from airdrop_gnc.nodes.graph_bench import measure_graph
            result.update(measure_graph(None if args.json else
                                        lambda what: print(f'  {what}', file=sys.stderr)))
        if args.json:
            print_json(result)
        else:
            for k, v in result.items():
                print(f'{k:32s} {v:.4g}' if isinstance(v, float) else f'{k:32s} {v}')
    return run(body)


if __name__ == '__main__':
    sys.exit(main())
