"""``airdrop-analyze BAG [--json] [--plots DIR] [--scenario NAME|PATH]``: a recorded drop.

Text summary by default, the full analysis as JSON with ``--json``.  A bad bag (missing,
corrupt, lacking a needed topic) or a plot directory that would be overwritten: one-line
error on stderr, exit code 2.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

__all__ = ['main', 'text_summary']


def _f(v, fmt='.2f', unit=''):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return '-'
    return f'{v:{fmt}}{unit}'


def text_summary(a: dict) -> str:
    lines = [f'bag: {a["bag"]}',
             f'landed: {"yes" if a["landed"] else "no (bag ends before touchdown)"}',
             f'flight time: {_f(a["flight_time_s"], ".1f", " s")}',
             f'miss: {_f(a["miss_m"], ".1f", " m")}   landing (E, N): '
             f'({a["landing_enu_m"][0]:.1f}, {a["landing_enu_m"][1]:.1f}) m   target: '
             + ('-' if a.get('target_enu_m') is None else
                f'({a["target_enu_m"][0]:.1f}, {a["target_enu_m"][1]:.1f}) m'),
             f'final heading to wind: {_f(a["final_heading_to_wind_deg"], ".1f", " deg")}',
             f'touchdown: vertical {_f(a["touchdown_vertical_mps"])} m/s, horizontal '
             f'{_f(a["touchdown_horizontal_mps"])} m/s',
             'phases: ' + (', '.join(f'{p["name"]}@{p["start_s"]:.1f}s' for p in a['phases'])
                           or '-')]
    n = a.get('navigation_error')
    if n:
        lines.append(f'navigation error: horizontal rms {_f(n["horizontal_rms_m"])} m '
                     f'(max {_f(n["horizontal_max_m"])}), vertical rms '
                     f'{_f(n["vertical_rms_m"])} m, velocity rms {_f(n["velocity_rms_mps"])} '
                     f'm/s, heading rms {_f(n["heading_rms_deg"], ".1f")} deg')
    w = a.get('wind_error')
    if w:
        lines.append(f'wind error after {_f(w["converged_from_s"], ".1f", " s")}: rms '
                     f'{_f(w["rms_mps"])} m/s ({w["samples"]} samples)')
    c = a.get('control_effort')
    if c:
        lines.append('control effort: ' + ', '.join(f'{k} {_f(v, ".3f")}' for k, v in c.items()))
    gaps = {k: v['gaps'] for k, v in a.get('topics', {}).items() if v['gaps']}
    lines.append(f'topics: {len(a.get("topics", {}))}, with gaps: '
                 + (', '.join(f'{k} ({len(v)})' for k, v in gaps.items()) or 'none'))
    return '\n'.join(lines)


def _clean(x):
    """JSON-ready copy: NaN / inf -> None."""
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, float) and not math.isfinite(x):
        return None
    return x


def main(argv=None) -> int:
    from airdrop_gnc.traces.errors import BagError
    p = argparse.ArgumentParser(prog='airdrop-analyze', description=__doc__.split('\n')[0])
    p.add_argument('bag', help='rosbag2 directory (or a .mcap / .db3 file)')
    p.add_argument('--json', action='store_true', help='print the full analysis as JSON')
    p.add_argument('--plots', metavar='DIR', help='write PNG plots into DIR (not overwritten)')
    p.add_argument('--scenario', metavar='NAME|PATH',
                   help='take target and wind from this scenario, not from the bag')
    args = p.parse_args(argv)
    try:
        from airdrop_gnc.traces.analyze import load_analysis_data
        data = load_analysis_data(args.bag, args.scenario)
        plots = []
        if args.plots:
            from airdrop_gnc.traces.plots import write_plots
            plots = write_plots(data, args.plots)
    except (BagError, FileExistsError) as err:
        print(f'airdrop-analyze: error: {err}', file=sys.stderr)
        return 2
    except Exception as err:     # e.g. a bad scenario file
        print(f'airdrop-analyze: error: {type(err).__name__}: {err}', file=sys.stderr)
        return 2
    if args.json:
        out = _clean(data.summary)
        if plots:
            out['plots'] = [str(x) for x in plots]
        print(json.dumps(out, indent=2, allow_nan=False, default=str))
    else:
        print(text_summary(data.summary))
        for x in plots:
            print(f'plot: {x}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
