"""Motor drive box: the position loop that turns a line setpoint into a motor command.

Seed 002 section 4.3.2 steps (7)-(9): the master controller sends the control quantity
(here a line-pull setpoint [m]) to the motor drive control box, which drives the winch
motor and reads back the potentiometer coaxial to the capstan.

The loop is a PI controller on the potentiometer reading, with

* a deadband: errors within ``deadband_m`` count as zero, and outside it the error is
  shrunk by the deadband (no jump in command at its edge).  The integrator keeps its
  value inside the deadband, so the command that holds the line against its tension
  stays on (the winch is back-drivable: a zero command lets a loaded line pay out);
* the full-stroke end as a special case: a setpoint at (or clamped to) full stroke
  seeks the end stop at the command limit, so "full brake" ends at exactly full stroke
  as fast as the winch can pull, and the motor is then held against the stop (stall
  current and heating are not modelled); the integrator is held meanwhile.  The zero
  end keeps the normal loop: a loaded line pays out onto the zero stop by itself;
* a command limit ``command_limit`` (<= 1);
* anti-windup by conditional integration: the integrator integrates only until the
  output reaches the limit in the direction of the error, not beyond, and its own
  contribution is clamped to +-``command_limit``.

Refused and faulty inputs.  The drive box keeps its data and says what is wrong:

* a setpoint outside [0, full_stroke_m] is clamped to the stroke and flagged
  (``setpoint_clamped``);
* a NaN / infinite setpoint is ignored: the last valid setpoint is held and the fault
  ``'setpoint_not_finite'`` is reported;
* a NaN / infinite potentiometer reading (a broken wiper) gives a zero command
  (brakes released: the line pays out to the unbraked glide under its own load), the
  integrator is held and the fault ``'potentiometer_not_finite'`` is reported.

The command is always a finite number in [-command_limit, command_limit].
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from airdrop_sim.params_io import spec, validate

from airdrop_sim import checks as _checks

__all__ = ['DriveBoxParams', 'DriveState', 'DriveOutput', 'drive_initial_state',
           'drive_step', 'FAULT_SETPOINT_NOT_FINITE', 'FAULT_POT_NOT_FINITE']

FAULT_SETPOINT_NOT_FINITE = 'setpoint_not_finite'
FAULT_POT_NOT_FINITE = 'potentiometer_not_finite'


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class DriveBoxParams:
    """Drive-box position loop.  Defaults are tuned for the default ``WinchParams``.

    * ``kp_per_m`` 10 /m: full drive at 10 cm of error.  With the 0.5 m/s no-load line
      speed the loop gain is 5 /s; with the 0.1 s motor lag the small-signal closed loop
      has omega_n = 7.1 rad/s (1.1 Hz) and damping 0.71.
    * ``ki_per_m_s`` 4 /(m s): removes the droop of the P loop under load (0.2 of drive
      holds 200 N) in about a second without adding overshoot at the default gains.
    * ``deadband_m`` 2 mm: four potentiometer noise sigmas (0.5 mm), so noise alone
      rarely moves the motor; 0.15 % of the stroke.
    * ``command_limit`` 1.0: full drive available.
    """

    full_stroke_m: float = _f(1.30, gt=0.0, le=5.0, doc='setpoints are clamped to [0, this]')
    kp_per_m: float = _f(10.0, gt=0.0, doc='command fraction per metre of error')
    ki_per_m_s: float = _f(8.0, ge=0.0, doc='command fraction per metre-second of error')
    deadband_m: float = _f(0.002, ge=0.0, lt=0.1)
    command_limit: float = _f(1.0, gt=0.0, le=1.0)

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True)
class DriveState:
    """Drive-box memory.

    Attributes:
        setpoint_m: the last valid (clamped) setpoint [m].
        integral_m_s: integral of the deadbanded error [m s].
    """

    setpoint_m: float = 0.0
    integral_m_s: float = 0.0


@dataclass(frozen=True)
class DriveOutput:
    """What one drive-box step produces.

    Attributes:
        command: motor drive fraction in [-command_limit, command_limit].
        error_m: setpoint used minus potentiometer reading [m] (NaN only if the reading
            itself was not finite).
        saturated: the PI output reached or exceeded the command limit.
        setpoint_m: the setpoint actually used [m] (clamped, or held on a fault).
        setpoint_clamped: the requested setpoint was outside the stroke and was clamped.
        fault: None, or the fault names joined by ',' (``'setpoint_not_finite'``,
            ``'potentiometer_not_finite'``).
    """

    command: float
    error_m: float
    saturated: bool
    setpoint_m: float
    setpoint_clamped: bool
    fault: str | None


def drive_initial_state(params: DriveBoxParams, setpoint_m: float = 0.0) -> DriveState:
    """A drive box at rest holding ``setpoint_m`` (clamped to the stroke)."""
    sp = _checks.finite('drive_initial_state', 'setpoint_m', setpoint_m)
    return DriveState(setpoint_m=min(max(sp, 0.0), params.full_stroke_m), integral_m_s=0.0)


def _as_float(value) -> float:
    if isinstance(value, bool):
        return math.nan
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def drive_step(state: DriveState, setpoint_m: float, potentiometer_m: float,
               params: DriveBoxParams, dt: float) -> tuple[DriveState, DriveOutput]:
    """One control period of the drive box.

    Args:
        state: drive-box memory.
        setpoint_m: requested line pull [m] from the master controller.
        potentiometer_m: the latest potentiometer reading [m].
        params: loop parameters.
        dt: control period [s], > 0.

    Raises:
        ValueError: only for a bad ``dt`` (the caller's bug, not a hardware input).
    """
    dt = _checks.time_step('drive_step', dt)
    faults = []

    sp_raw = _as_float(setpoint_m)
    clamped = False
    if math.isfinite(sp_raw):
        sp = min(max(sp_raw, 0.0), params.full_stroke_m)
        clamped = sp != sp_raw
    else:
        sp = state.setpoint_m
        faults.append(FAULT_SETPOINT_NOT_FINITE)

    pot = _as_float(potentiometer_m)
    if not math.isfinite(pot):
        faults.append(FAULT_POT_NOT_FINITE)
        new_state = DriveState(setpoint_m=sp, integral_m_s=state.integral_m_s)
        return new_state, DriveOutput(command=0.0, error_m=math.nan, saturated=False,
                                      setpoint_m=sp, setpoint_clamped=clamped,
                                      fault=','.join(faults))

    limit = params.command_limit
    error = sp - pot
    if sp >= params.full_stroke_m:
        # full brake asked: seek the end stop at the command limit; integrator held
        new_state = DriveState(setpoint_m=sp, integral_m_s=state.integral_m_s)
        return new_state, DriveOutput(command=limit, error_m=error, saturated=True,
                                      setpoint_m=sp, setpoint_clamped=clamped,
                                      fault=','.join(faults) if faults else None)
    if abs(error) <= params.deadband_m:
        e_eff = 0.0
    else:
        e_eff = error - math.copysign(params.deadband_m, error)

    integral = state.integral_m_s
    if params.ki_per_m_s > 0.0:
        i_max = limit / params.ki_per_m_s
        candidate = min(max(integral + e_eff * dt, -i_max), i_max)
        u_try = params.kp_per_m * e_eff + params.ki_per_m_s * candidate
        winding_up = abs(u_try) > limit and u_try * e_eff > 0.0
        if not winding_up:
            integral = candidate
        else:
            # integrate only up to the value that puts the output on the limit
            at_limit = (math.copysign(limit, u_try) - params.kp_per_m * e_eff) \
                / params.ki_per_m_s
            if e_eff > 0.0:
                integral = max(integral, min(at_limit, candidate))
            else:
                integral = min(integral, max(at_limit, candidate))
    u_raw = params.kp_per_m * e_eff + params.ki_per_m_s * integral
    saturated = abs(u_raw) >= limit
    command = min(max(u_raw, -limit), limit)

    new_state = DriveState(setpoint_m=sp, integral_m_s=integral)
    return new_state, DriveOutput(command=command, error_m=error, saturated=saturated,
                                  setpoint_m=sp, setpoint_clamped=clamped,
                                  fault=','.join(faults) if faults else None)
