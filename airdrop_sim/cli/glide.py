"""airdrop-glide: an open-loop glide of a preset from its trim, with a brake manoeuvre."""

from __future__ import annotations

import argparse
import math
import sys
import time

import numpy as np

from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.cli.common import print_json, run
from airdrop_sim.model import state as st
from airdrop_sim.model.presets import DEFAULT_PRESET, load_params
from airdrop_sim.model.simulate import Plant, simulate


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog='airdrop-glide',
        description='Fly a preset open loop from its steady glide: straight, then a brake '
                    'step at --manoeuvre-at-s; print a summary and optionally plot it.')
    ap.add_argument('--preset', default=DEFAULT_PRESET, help='preset name or YAML file')
    ap.add_argument('--altitude-m', type=float, default=1500.0,
                    help='start height above the ground (sea-level drop zone) [m]')
    ap.add_argument('--duration-s', type=float, default=120.0, help='flight time [s]')
    ap.add_argument('--manoeuvre-at-s', type=float, default=20.0,
                    help='time of the brake step [s]')
    ap.add_argument('--brake-left', type=float, default=0.0,
                    help='left brake after the step, fraction of the stroke')
    ap.add_argument('--brake-right', type=float, default=0.3,
                    help='right brake after the step, fraction of the stroke')
    ap.add_argument('--numpy', action='store_true', help='use the pure-numpy kernel')
    ap.add_argument('--json', action='store_true', help='print the summary as JSON')
    ap.add_argument('--plot', metavar='FILE.png', help='plot the glide to this file')
    return ap


def summarise(traj, wall_s: float) -> dict:
    x = traj.x
    pos = x[:, st.JOINT_POSITION_NED]
    vel = x[:, st.JOINT_VELOCITY_NED]
    psi = np.unwrap(np.arctan2(vel[:, 1], vel[:, 0]))
    tail = traj.t_s > traj.t_s[-1] - 10.0
    rate = np.polyfit(traj.t_s[tail], psi[tail], 1)[0] if tail.sum() > 2 else float('nan')
    return {'flight_time_s': float(traj.t_s[-1] - traj.t_s[0]),
            'touchdown_s': traj.touchdown_s,
            'distance_m': float(np.hypot(*(pos[-1, :2] - pos[0, :2]))),
            'height_lost_m': float(pos[-1, 2] - pos[0, 2]),
            'final_horizontal_speed_mps': float(np.hypot(vel[-1, 0], vel[-1, 1])),
            'final_descent_speed_mps': float(vel[-1, 2]),
            'final_turn_rate_deg_s': float(math.degrees(rate)),
            'wall_s': wall_s}


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        for name in ('brake_left', 'brake_right'):
            v = getattr(args, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f'--{name.replace("_", "-")} must be in [0, 1], got {v}')
        if not (args.duration_s > 0 and args.altitude_m > 0):
            raise ValueError('--duration-s and --altitude-m must be positive')
        params = load_params(args.preset)
        plant = Plant.build(params, compiled=not args.numpy)
        trim = trim_glide(plant, args.altitude_m)
        x0 = trim.state.copy()
        after = (args.brake_left, args.brake_right)
        law = lambda t, x: after if t >= args.manoeuvre_at_s else (0.0, 0.0)  # noqa: E731
        t0 = time.perf_counter()
        traj = simulate(plant, x0, args.duration_s, controls=law)
        wall = time.perf_counter() - t0
        summary = {'preset': params.name, 'trim_at_start': trim.summary(),
                   **summarise(traj, wall)}
        if args.json:
            print_json(summary)
        else:
            for k, v in summary.items():
                print(f'{k:28s} {v}')
        if args.plot:
            from airdrop_sim.analysis.plots import plot_glide
            plot_glide(params.name, traj, args.plot)
            print(f'glide plot written to {args.plot}', file=sys.stderr)
    return run(body)


if __name__ == '__main__':
    sys.exit(main())
