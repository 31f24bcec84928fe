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


def add_dropsonde_argument(ap: argparse.ArgumentParser) -> None:
    """--dropsonde SCALE,TURN_DEG: tell the mission the scenario's own mean wind profile."""
    ap.add_argument('--dropsonde', metavar='SCALE,TURN_DEG', type=dropsonde_error, default=None,
                    help="give the mission a wind forecast: the scenario's own mean wind "
                         "profile (no turbulence, no gusts), its speed times SCALE and its "
                         "direction turned by TURN_DEG (1,0: exact; 1.2,20: 20 %% too strong "
                         "and turned 20 deg); replaces the scenario's wind_forecast")


def dropsonde_error(text: str) -> tuple[float, float]:
    """Parse 'SCALE,TURN_DEG' (a scale in [0, 3], a turn in [-180, 180] deg)."""
    try:
        values = float_list(text)
    except argparse.ArgumentTypeError:
        values = []
    if len(values) != 2 or not 0.0 <= values[0] <= 3.0 or not -180.0 <= values[1] <= 180.0:
        raise argparse.ArgumentTypeError(
            f'expected SCALE,TURN_DEG with SCALE in [0, 3] and TURN_DEG in [-180, 180], '
            f'got {text!r}')
    return values[0], values[1]


def with_dropsonde(scenario, error):
    """``scenario`` told its own mean wind profile (``--dropsonde``), or as it is."""
    if error is None:
        return scenario
    from airdrop_sim.drop.dropsonde import with_dropsonde_forecast
    return with_dropsonde_forecast(scenario, speed_scale=error[0], turn_deg=error[1])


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
