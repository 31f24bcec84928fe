"""airdrop-replay: re-run navigation (and guidance) open loop against a recorded drop.

Starts fresh ``navigation`` (and ``guidance``) nodes, the ``player`` as their lockstep
leader on the recorded bag and a ``recorder`` for their outputs, then compares the new
estimate with the recorded one.  The nodes get the parameters ``airdrop-graph`` gives
them for ``--preset`` / ``--scenario`` / ``--seed`` (those of the recorded drop, or
others to study a change).  DDS stays on this machine unless the environment says
otherwise.
"""

from __future__ import annotations

import argparse
import sys

from airdrop_sim.cli.common import print_json, run


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(prog='airdrop-replay', description=__doc__.splitlines()[0])
    ap.add_argument('bag', help='the recorded drop')
    ap.add_argument('out', help='the (new) bag for the re-run nodes\' outputs')
    ap.add_argument('--nodes', default='navigation',
                    help='comma-separated: navigation, guidance (default navigation)')
    ap.add_argument('--preset', default='gpdas', help='preset of the recorded drop')
    ap.add_argument('--scenario', default='steady_wind', help='scenario of the recorded drop')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--start-offset-s', type=float, default=0.0,
                    help='start this far into the bag (the nodes start fresh there)')
    ap.add_argument('--run-dir', metavar='DIR', help='params files and node logs (default: temp)')
    ap.add_argument('--timeout-s', type=float, default=1800.0, help='wall-time limit')
    ap.add_argument('--json', action='store_true', help='print the comparison as JSON')
    return ap


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        from airdrop_gnc.graph.config import node_parameters
        from airdrop_gnc.graph.replay import replay_bag
        from airdrop_gnc.traces.compare import compare_estimates
        from airdrop_gnc.traces.reader import open_bag
        from airdrop_sim.drop.run import drop_setup
        from airdrop_sim.model.presets import load_params
        from airdrop_sim.scenario import load_scenario
        open_bag(args.bag).close()               # a clear error before any node starts
        params, scenario = load_params(args.preset), load_scenario(args.scenario)
        parameters = node_parameters(preset=args.preset, scenario_ref=args.scenario,
                                     params=params, scenario=scenario,
                                     config=drop_setup(params, scenario), seed=args.seed,
                                     lockstep=True)
        nodes = [n.strip() for n in args.nodes.split(',') if n.strip()]
        replay_bag(args.bag, args.out, node_parameters=parameters, nodes=nodes,
                   start_offset_s=args.start_offset_s, run_dir=args.run_dir,
                   timeout_s=args.timeout_s,
                   progress=None if args.json else lambda: print('  replaying ...',
                                                                 file=sys.stderr))
        c = compare_estimates(args.bag, args.out)
        if args.json:
            print_json(c)
            return
        print(f'replayed {", ".join(nodes)} over {c["common_span_s"][0]:.2f}-'
              f'{c["common_span_s"][1]:.2f} s into {args.out}')
        print(f'  /nav/odom: {c["identical_messages"]} of {c["recorded_count"]} identical; '
              f'max difference {c["max_position_diff_m"]:.3g} m, '
              f'{c["max_velocity_diff_mps"]:.3g} m/s, {c["max_attitude_diff_deg"]:.3g} deg')
        for topic, n in c['topics'].items():
            print(f'  {topic}: {n["identical"]} of {n["recorded"]} recorded identical '
                  f'({n["replayed"]} replayed)')
    return run(body)


if __name__ == '__main__':
    raise SystemExit(main())
