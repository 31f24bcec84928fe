"""The steering pair: left and right winch, each with its drive box, under line load.

One call advances the hardware-in-the-loop chain of seed 002 section 4.3.2 for both
sides: the setpoints from the master controller (step 7) go to the drive boxes, which
command the winch motors (step 8) from the potentiometer readings (step 9), while the
load simulator (step 4) applies the steering-line tension computed from the canopy's
dynamic pressure and each side's deflection.

The setpoints are held over the call (zero-order hold from the flight computer); the
drive boxes and winches run at ``substep_max_s`` or faster inside it, so the caller may
step at its own rate (e.g. the 4 Hz control output of seed 002).  Each drive box reads
the potentiometer value its winch produced on the previous substep (kept in the state).

Outputs are arrays of shape (2,), index 0 = left, 1 = right.  ``events`` lists the
conditions that began during the call (edge-triggered, so a 60 s push into a stop gives
one ``'left_stroke_limit'``); the level flags are in the outputs.  Event names are
``'{side}_{condition}'`` with condition one of ``stroke_limit`` (driven into the
full-stroke stop), ``zero_stop`` (pressed against the zero end, e.g. a loaded line
paying out onto it), ``setpoint_clamped``, ``setpoint_not_finite``,
``potentiometer_not_finite``, ``line_tension_above_stall``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from airdrop_sim.params_io import ParameterError, spec, validate

from airdrop_sim import checks as _checks
from .drive_box import DriveBoxParams, DriveState, drive_initial_state, drive_step
from .line_load import LineLoadParams, line_tension_n
from .winch import (WinchParams, WinchState, read_potentiometer_m, winch_initial_state,
                    winch_step)

__all__ = ['SteeringParams', 'SteeringState', 'SteeringOutput', 'steering_initial_state',
           'steering_step', 'SIDES']

SIDES = ('left', 'right')


@dataclass(frozen=True)
class SteeringParams:
    """Both sides share one set of winch, drive-box and line-load parameters.

    Attributes:
        winch: winch, motor and potentiometer.
        drive: drive-box position loop; its ``full_stroke_m`` must equal the winch's.
        line_load: the load simulator.
        substep_max_s: longest internal step of the drive loop and winch [s]; the
            default 5 ms is a 200 Hz drive loop, well above the 1.1 Hz loop bandwidth.
    """

    winch: WinchParams = field(default_factory=WinchParams, metadata=spec())
    drive: DriveBoxParams = field(default_factory=DriveBoxParams, metadata=spec())
    line_load: LineLoadParams = field(default_factory=LineLoadParams, metadata=spec())
    substep_max_s: float = field(default=0.005, metadata=spec(gt=0.0, le=0.05))

    def __post_init__(self) -> None:
        validate(self)
        if self.drive.full_stroke_m != self.winch.full_stroke_m:
            raise ParameterError('drive.full_stroke_m',
                                 f'must equal winch.full_stroke_m = {self.winch.full_stroke_m}, '
                                 f'got {self.drive.full_stroke_m}')


@dataclass(frozen=True)
class SteeringState:
    """Both sides: winch states, drive-box states, last potentiometer readings [m] and
    the condition flags of the previous call (for edge-triggered events)."""

    winches: tuple[WinchState, WinchState]
    drives: tuple[DriveState, DriveState]
    potentiometer_m: tuple[float, float]
    active_conditions: frozenset = frozenset()


@dataclass(frozen=True)
class SteeringOutput:
    """Both sides at the end of the call (index 0 left, 1 right).

    Attributes:
        positions_m: true line pull [m].
        velocities_mps: line velocity over the last substep [m/s].
        potentiometer_m: potentiometer readings [m].
        tensions_n: line tension of the last substep [N].
        deflection_fraction: position / full stroke [-], in [0, 1].
        commands: last motor drive fractions [-].
        setpoints_m: setpoints the drive boxes used (clamped or held) [m].
        at_stroke_limit: a winch was driven into an end stop on the last substep.
        events: conditions that began during this call, e.g. ``'left_stroke_limit'``.
    """

    positions_m: np.ndarray
    velocities_mps: np.ndarray
    potentiometer_m: np.ndarray
    tensions_n: np.ndarray
    deflection_fraction: np.ndarray
    commands: np.ndarray
    setpoints_m: np.ndarray
    at_stroke_limit: np.ndarray
    events: tuple[str, ...]


def steering_initial_state(params: SteeringParams,
                           positions_m: tuple[float, float] = (0.0, 0.0)) -> SteeringState:
    """Both winches at rest at ``positions_m`` with the drive boxes holding them."""
    if len(positions_m) != 2:
        raise ValueError(f'steering_initial_state: positions_m needs 2 entries (left, right), '
                         f'got {positions_m!r}')
    winches = tuple(winch_initial_state(params.winch, p) for p in positions_m)
    drives = tuple(drive_initial_state(params.drive, w.position_m) for w in winches)
    pots = tuple(read_potentiometer_m(w.position_m, params.winch, None) for w in winches)
    return SteeringState(winches=winches, drives=drives, potentiometer_m=pots)


def steering_step(state: SteeringState, setpoints_m, q_bar_pa: float, canopy_area_m2: float,
                  params: SteeringParams, dt: float,
                  rng: np.random.Generator) -> tuple[SteeringState, SteeringOutput]:
    """Advance both steering winches by ``dt`` [s].

    Args:
        state: the pair's state.
        setpoints_m: (left, right) line-pull setpoints [m]; out-of-stroke values are
            clamped and NaN ones ignored by the drive boxes (both are reported).
        q_bar_pa: canopy dynamic pressure [Pa], >= 0, held over the call.
        canopy_area_m2: canopy reference area [m^2], > 0.
        params: hardware parameters.
        dt: call length [s], > 0.
        rng: source of the potentiometer noise (one stream for both sides).

    Raises:
        ValueError: ``setpoints_m`` is not two entries, or ``q_bar_pa``,
            ``canopy_area_m2`` or ``dt`` is bad (the message names it).
    """
    dt = _checks.time_step('steering_step', dt)
    q_bar = _checks.non_negative('steering_step', 'q_bar_pa', q_bar_pa)
    area = _checks.positive('steering_step', 'canopy_area_m2', canopy_area_m2)
    setpoints = tuple(setpoints_m)
    if len(setpoints) != 2:
        raise ValueError(f'steering_step: setpoints_m needs 2 entries (left, right), '
                         f'got {setpoints_m!r}')

    n_sub = max(1, math.ceil(dt / params.substep_max_s - 1e-9))
    h = dt / n_sub
    stroke = params.winch.full_stroke_m
    winches = list(state.winches)
    drives = list(state.drives)
    pots = list(state.potentiometer_m)
    seen: set[str] = set()
    last = [None, None]

    for _ in range(n_sub):
        for i, side in enumerate(SIDES):
            tension = line_tension_n(q_bar, area, winches[i].position_m / stroke,
                                     params.line_load)
            drives[i], d_out = drive_step(drives[i], setpoints[i], pots[i], params.drive, h)
            winches[i], w_out = winch_step(winches[i], d_out.command, tension,
                                           params.winch, h, rng)
            pots[i] = w_out.potentiometer_m
            last[i] = (d_out, w_out)
            if w_out.at_stroke_limit:
                end = 'stroke_limit' if w_out.position_m >= stroke else 'zero_stop'
                seen.add(f'{side}_{end}')
            if d_out.setpoint_clamped:
                seen.add(f'{side}_setpoint_clamped')
            for name in (d_out.fault.split(',') if d_out.fault else ()):
                seen.add(f'{side}_{name}')
            if w_out.fault:
                seen.add(f'{side}_{w_out.fault}')

    events = tuple(sorted(seen - state.active_conditions))
    new_state = SteeringState(winches=tuple(winches), drives=tuple(drives),
                              potentiometer_m=tuple(pots), active_conditions=frozenset(seen))
    d_outs = [d for d, _ in last]
    w_outs = [w for _, w in last]
    positions = np.array([w.position_m for w in w_outs])
    out = SteeringOutput(
        positions_m=positions,
        velocities_mps=np.array([w.velocity_mps for w in w_outs]),
        potentiometer_m=np.array([w.potentiometer_m for w in w_outs]),
        tensions_n=np.array([w.tension_n for w in w_outs]),
        deflection_fraction=positions / stroke,
        commands=np.array([d.command for d in d_outs]),
        setpoints_m=np.array([d.setpoint_m for d in d_outs]),
        at_stroke_limit=np.array([w.at_stroke_limit for w in w_outs]),
        events=events,
    )
    return new_state, out
