"""airdrop-modes: trim and flight modes of a preset over altitudes and line lengths."""

from __future__ import annotations

import argparse
import dataclasses
import sys

from airdrop_sim.analysis.linearise import linearise
from airdrop_sim.analysis.modes import flight_modes
from airdrop_sim.analysis.trim import trim_glide
from airdrop_sim.cli.common import float_list, print_json, run
from airdrop_sim.model.presets import DEFAULT_PRESET, load_params
from airdrop_sim.model.simulate import Plant


def build_parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog='airdrop-modes',
        description='Steady-glide trim and linearised flight modes (seed 000 eq. 6) of a '
                    'preset, at each altitude x line-length/span combination.')
    ap.add_argument('--preset', default=DEFAULT_PRESET,
                    help='preset name (gpdas, cimsa_p1, snowflake) or a YAML file')
    ap.add_argument('--altitudes', type=float_list, default=[0.0],
                    help='comma-separated altitudes above sea level [m] (default 0)')
    ap.add_argument('--line-to-span', type=float_list, default=None,
                    help="comma-separated line length / span ratios (default: the preset's)")
    ap.add_argument('--brake', type=float, default=0.0,
                    help='symmetric brake, fraction of the full stroke (default 0)')
    ap.add_argument('--json', action='store_true', help='print JSON instead of tables')
    ap.add_argument('--plot', metavar='FILE.png', help='draw the root loci to this file')
    return ap


def analyse(params, altitudes, ratios, brake=0.0):
    """One point per altitude x line/span: trim summary and modes."""
    points = []
    for ratio in ratios:
        par = params
        if ratio is not None:
            canopy = dataclasses.replace(params.canopy, line_length_m=ratio * params.canopy.span_m)
            par = dataclasses.replace(params, canopy=canopy)
        plant = Plant.build(par)
        for h in altitudes:
            trim = trim_glide(plant, h, brake)
            modes = flight_modes(linearise(plant, trim))
            points.append({'altitude_m': h,
                           'line_to_span': par.canopy.line_length_m / par.canopy.span_m,
                           'trim': trim.summary(), 'modes': [m.to_json() for m in modes]})
    return points


def format_tables(name: str, points) -> str:
    lines = [f'preset {name}', '',
             f'{"alt m":>7} {"L/b":>5} {"V m/s":>7} {"u m/s":>7} {"w m/s":>6} '
             f'{"horiz":>7} {"desc":>6} {"L/D":>6} {"alpha":>7} {"theta":>7}']
    for pt in points:
        t = pt['trim']
        lines.append(f'{pt["altitude_m"]:7.0f} {pt["line_to_span"]:5.2f} {t["airspeed_mps"]:7.2f} '
                     f'{t["u_mps"]:7.2f} {t["w_mps"]:6.2f} {t["horizontal_speed_mps"]:7.2f} '
                     f'{t["descent_speed_mps"]:6.2f} {t["glide_ratio"]:6.2f} '
                     f'{t["alpha_deg"]:7.2f} {t["theta_deg"]:7.2f}')
    for pt in points:
        lines += ['', f'modes at {pt["altitude_m"]:.0f} m, line/span {pt["line_to_span"]:.2f}',
                  f'  {"mode":<16} {"period s":>9} {"damping":>8} {"eigenvalue":>24}']
        for m in pt['modes']:
            period = '-' if m['period_s'] is None else f'{m["period_s"]:.2f}'
            re, im = m['eigenvalue']
            lines.append(f'  {m["name"]:<16} {period:>9} {m["damping"]:8.3f} '
                         f'{re:11.4f} {im:+11.4f}j')
    return '\n'.join(lines)


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)

    def body():
        params = load_params(args.preset)
        ratios = args.line_to_span or [None]
        points = analyse(params, args.altitudes, ratios, args.brake)
        if args.json:
            print_json({'preset': params.name, 'points': points})
        else:
            print(format_tables(params.name, points))
        if args.plot:
            from airdrop_sim.analysis.plots import plot_root_loci
            plot_root_loci(params.name, points, args.plot)
            print(f'root loci written to {args.plot}', file=sys.stderr)
    return run(body)


if __name__ == '__main__':
    sys.exit(main())
