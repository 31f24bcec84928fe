"""Shared pieces of the command-line tools: argument parsing helpers and output."""

from __future__ import annotations

import argparse
import json
import math
import sys

from airdrop_sim.params_io import ParameterError


def float_list(text: str) -> list[float]:
    """Parse '0,2500,5000' into floats; argparse reports the error."""
    try:
        values = [float(v) for v in text.split(',') if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f'expected comma-separated numbers, got {text!r}')
    if not values or not all(math.isfinite(v) for v in values):
        raise argparse.ArgumentTypeError(f'expected finite numbers, got {text!r}')
    return values


def add_gnc_set_argument(ap: argparse.ArgumentParser) -> None:
    """--set PATH=VALUE (repeatable): a field of the drop's GNC configuration."""
    ap.add_argument('--set', dest='gnc_set', action='append', default=[], metavar='PATH=VALUE',
                    help='set a field of the GNC configuration, e.g. '
                         'guidance.heading_gain_per_s=0.8 or master.turn.kp=0.5 (repeatable; '
                         'validated like a preset; nothing derived from it is recomputed)')


def gnc_config_with_sets(params, scenario, texts):
    """(config, assignments): ``drop_setup``'s configuration with the ``--set`` texts
    applied, or (None, {}) when there are none (each drop then sets itself up)."""
    from airdrop_sim.drop.gnc_overrides import apply_overrides, parse_assignments
    assignments = parse_assignments(texts)
    if not assignments:
        return None, {}
    from airdrop_sim.drop.run import drop_setup
    return apply_overrides(drop_setup(params, scenario), assignments), assignments


def sets_suffix(assignments) -> str:
    """', PATH=VALUE' per ``--set``, for a result's headline ('' when there are none)."""
    return ''.join(f', {k}={v}' for k, v in assignments.items())


def print_json(obj) -> None:
    json.dump(obj, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write('\n')


def fail(message: str, code: int = 2) -> int:
    print(f'error: {message}', file=sys.stderr)
    return code


def run(main_body) -> int:
    """Run a CLI body, turning expected errors into a message and exit code 2."""
    try:
        return main_body() or 0
    except ParameterError as err:
        return fail(str(err))
    except (ValueError, RuntimeError, OSError) as err:
        return fail(str(err))
