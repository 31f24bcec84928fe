"""One steering winch: geared DC motor, capstan, steering line, coaxial potentiometer.

Seed 002 section 4.3.2 steps (8)-(9): the motor drive box commands the line actuator,
"which controls the motor to drive the winch to rotate and pull the manipulation line",
and "the potentiometer coaxial to the capstan follows the same angle of rotation and
provides real-time feedback to the motor drive control box".

Sign and units.  Line position ``position_m`` is how far the line is pulled in [m]:
0 is the rigged (unbraked) length, ``full_stroke_m`` the fully pulled line.  Positive
velocity reels the line in.  The line tension [N] always acts to pay the line out.

Physics, per step of length ``dt`` (a pure function of its inputs; the only randomness
is the potentiometer noise, drawn from the ``rng`` passed in):

1. Motor, linear torque-speed curve.  With drive fraction ``u`` in [-1, 1] (the PWM /
   armature-voltage fraction from the drive box) the motor torque is
   ``tau = tau_stall * u - (tau_stall / omega_no_load) * omega``; the line tension
   reflected through the capstan and gearbox opposes it with ``T * r / N``.  The motor
   speed therefore relaxes, with the motor time constant, towards the line speed

       v_target = v_no_load * (u - T / T_stall),
       v_no_load = omega_no_load * r / N,   T_stall = tau_stall * N / r.

   A heavy load slows reeling in and speeds paying out; above ``u * T_stall`` the motor
   is back-driven and the line pays out even under a pull command.  The lag is
   integrated exactly (exponential), so any ``dt`` is stable.
2. Rate limit: the motor speed is clamped to ``max_line_rate_mps`` (the drive box's
   speed governor).
3. Backlash: a kinematic play of ``backlash_m`` between motor side and line side; the
   line moves only when the motor has crossed the play.  This is the conservative
   model: it ignores that a steady tension keeps the gear teeth on one flank, and it
   also stands for slack in the steering line itself (seed 001 blames some of its small
   low-deflection effect on control-line slack).
4. End stops: the line is held in [0, full_stroke_m] exactly.  Driving into a stop zeroes
   the motor speed and reports ``at_stroke_limit``; the motor side can sit at most half
   the play beyond the stop.
5. Potentiometer: coaxial to the capstan, so it reads the line position (after the
   backlash), plus Gaussian noise of ``pot_noise_sigma_m``, quantised by an ADC of
   ``pot_adc_bits`` spanning [0, full_stroke_m] and clipped to that span.

Not modelled: gearbox efficiency and friction (the stall figures are at the line),
motor current limit and heating while stalled on a stop, line stretch, capstan wrap
radius growth.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from airdrop_sim.params_io import ParameterError, spec, validate

from airdrop_sim import checks as _checks

__all__ = ['WinchParams', 'WinchState', 'WinchOutput', 'winch_initial_state',
           'winch_step', 'read_potentiometer_m', 'FAULT_TENSION_ABOVE_STALL']

FAULT_TENSION_ABOVE_STALL = 'line_tension_above_stall'


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class WinchParams:
    """Winch, motor and potentiometer parameters.  Defaults: an assumed 125 W geared DC
    winch sized for the CIMSA P1 (900 ft^2, 600 kg) steering lines.

    * ``full_stroke_m`` 1.30 m: the CIMSA P1 full servo stroke (seed 001, seed_tables
      ``cimsa_p1.steering_stroke_full_m``).
    * ``capstan_radius_m`` 0.04 m and ``gear_ratio`` 50: an 80 mm drum; 1.30 m of stroke
      is 5.2 capstan turns, within a 10-turn potentiometer.
    * ``motor_stall_torque_nm`` 0.8 N m at the motor: 0.8 * 50 / 0.04 = 1000 N stall
      line tension, 2.5 times the ~390 N the load simulator gives per side at full stroke
      for a 90 m^2 canopy at q_bar = 150 Pa, so the winch holds full brake with margin.
    * ``motor_no_load_speed_rad_s`` 625 rad/s (5970 rpm): 625 * 0.04 / 50 = 0.5 m/s of
      no-load line speed; peak mechanical power 0.8 * 625 / 4 = 125 W.
    * ``motor_time_constant_s`` 0.1 s: the mechanical time constant J omega_0 / tau_stall
      of a rotor + reflected drum inertia of ~1.3e-4 kg m^2; the electrical one (~1 ms)
      is folded in.  Notes-gnc section 4 uses 0.2 s for a whole servo; the closed drive
      loop adds to the motor's own lag.
    * ``max_line_rate_mps`` 0.4 m/s: full stroke in 3.3 s, a 0.5 s brake pulse (the ETH
      pulse scheme in notes-gnc section 4) is 0.2 m = 15 % of stroke, and a +-0.13 m
      (10 % stroke) sinusoid at 0.5 Hz, the low end of the 0.5-2 Hz winch bandwidth
      assumed in notes-gnc, needs only 0.41 m/s.  It sits below the 0.5 m/s no-load
      speed so the governor, not the motor curve, sets the speed under light load.
    * ``backlash_m`` 5 mm: gearbox play reflected to the line (about 7 deg at the drum)
      plus line slack.
    * ``pot_noise_sigma_m`` 0.5 mm and ``pot_adc_bits`` 12: a conductive-plastic
      multi-turn pot on a 12-bit ADC over the stroke, LSB 1.30 / 4095 = 0.32 mm.
    """

    full_stroke_m: float = _f(1.30, gt=0.0, le=5.0, doc='line travel from 0 to the end stop')
    capstan_radius_m: float = _f(0.04, gt=0.0, le=0.5)
    gear_ratio: float = _f(50.0, ge=1.0, doc='motor turns per capstan turn')
    motor_stall_torque_nm: float = _f(0.8, gt=0.0, doc='at the motor shaft, full drive')
    motor_no_load_speed_rad_s: float = _f(625.0, gt=0.0, doc='at the motor shaft, full drive')
    motor_time_constant_s: float = _f(0.1, gt=0.0, le=2.0,
                                      doc='first-order lag of the motor speed')
    max_line_rate_mps: float = _f(0.4, gt=0.0, doc='speed governor, both directions')
    backlash_m: float = _f(0.005, ge=0.0, doc='play between motor side and line')
    pot_noise_sigma_m: float = _f(0.0005, ge=0.0, doc='1-sigma potentiometer noise')
    pot_adc_bits: int = _f(12, ge=1, le=24, doc='ADC spanning [0, full_stroke_m]')

    def __post_init__(self) -> None:
        validate(self)
        if self.backlash_m >= 0.5 * self.full_stroke_m:
            raise ParameterError('backlash_m', f'must be < full_stroke_m / 2 = '
                                 f'{0.5 * self.full_stroke_m}, got {self.backlash_m}')

    @property
    def stall_line_tension_n(self) -> float:
        """Line tension that stalls the motor at full drive [N]."""
        return self.motor_stall_torque_nm * self.gear_ratio / self.capstan_radius_m

    @property
    def no_load_line_speed_mps(self) -> float:
        """Line speed of the unloaded motor at full drive, before the governor [m/s]."""
        return self.motor_no_load_speed_rad_s * self.capstan_radius_m / self.gear_ratio

    @property
    def pot_lsb_m(self) -> float:
        """Potentiometer quantisation step [m]."""
        return self.full_stroke_m / (2 ** self.pot_adc_bits - 1)


@dataclass(frozen=True)
class WinchState:
    """State of one winch.

    Attributes:
        position_m: line pull [m], in [0, full_stroke_m].
        velocity_mps: line velocity over the last step [m/s] (+ reels in).
        motor_velocity_mps: motor speed expressed as line speed [m/s] (the lag state).
        backlash_offset_m: line position minus motor-side position [m], within
            +-backlash_m / 2; -backlash_m / 2 means the play is taken up for pulling in.
    """

    position_m: float = 0.0
    velocity_mps: float = 0.0
    motor_velocity_mps: float = 0.0
    backlash_offset_m: float = 0.0

    @property
    def motor_position_m(self) -> float:
        """Motor-side position expressed as line pull [m]."""
        return self.position_m - self.backlash_offset_m


@dataclass(frozen=True)
class WinchOutput:
    """What one winch step produces.

    Attributes:
        position_m: true line pull [m].
        velocity_mps: true line velocity over the step [m/s].
        motor_velocity_mps: motor speed as line speed at the end of the step [m/s].
        potentiometer_m: potentiometer reading [m] (noisy, quantised).
        tension_n: the line tension applied during the step [N].
        at_stroke_limit: the winch was driven (or back-driven) into an end stop.
        fault: ``'line_tension_above_stall'`` when the load exceeds what the motor can
            hold at full drive (the line pays out whatever the command), else None.
    """

    position_m: float
    velocity_mps: float
    motor_velocity_mps: float
    potentiometer_m: float
    tension_n: float
    at_stroke_limit: bool
    fault: str | None


def winch_initial_state(params: WinchParams, position_m: float = 0.0) -> WinchState:
    """A winch at rest at ``position_m`` with the play taken up for pulling in (as a
    taut line leaves it)."""
    x = _checks.finite('winch_initial_state', 'position_m', position_m)
    if not 0.0 <= x <= params.full_stroke_m:
        raise ValueError(f'winch_initial_state: position_m must be in [0, '
                         f'{params.full_stroke_m}], got {position_m!r}')
    return WinchState(position_m=x, backlash_offset_m=-0.5 * params.backlash_m)


def read_potentiometer_m(position_m: float, params: WinchParams,
                         rng: np.random.Generator | None) -> float:
    """Potentiometer reading [m] of a line at ``position_m``: noise, then the ADC.

    ``rng=None`` gives the noise-free (quantised only) reading.
    """
    lsb = params.pot_lsb_m
    top = 2 ** params.pot_adc_bits - 1
    x = position_m
    if rng is not None and params.pot_noise_sigma_m > 0.0:
        x += params.pot_noise_sigma_m * float(rng.standard_normal())
    code = min(max(round(x / lsb), 0), top)
    return code * lsb


def winch_step(state: WinchState, command: float, line_tension_n: float,
               params: WinchParams, dt: float,
               rng: np.random.Generator) -> tuple[WinchState, WinchOutput]:
    """Advance one winch by ``dt`` [s] under motor drive fraction ``command``.

    Args:
        state: the winch state.
        command: motor drive fraction in [-1, 1] (+ reels in), from the drive box.
        line_tension_n: steering-line tension during the step [N], >= 0.
        params: winch parameters.
        dt: step length [s], > 0.
        rng: source of the potentiometer noise.

    Raises:
        ValueError: ``command`` is not a finite number in [-1, 1] (the drive box must
            never send that), or the tension or ``dt`` is not finite / out of range.
    """
    if isinstance(command, bool) or not isinstance(command, (int, float, np.floating,
                                                             np.integer)):
        raise ValueError(f'winch_step: command (motor drive fraction) must be a real number '
                         f'in [-1, 1], got {command!r}')
    u = float(command)
    if not (math.isfinite(u) and -1.0 <= u <= 1.0):
        raise ValueError(f'winch_step: command (motor drive fraction) must be finite and in '
                         f'[-1, 1], got {command!r}; refused')
    tension = _checks.non_negative('winch_step', 'line_tension_n', line_tension_n)
    dt = _checks.time_step('winch_step', dt)
    if rng is None and params.pot_noise_sigma_m > 0.0:
        raise ValueError('winch_step: rng is None but pot_noise_sigma_m > 0; pass a '
                         'numpy Generator (read_potentiometer_m(..., rng=None) is the '
                         'noise-free reading)')

    stroke = params.full_stroke_m
    half_play = 0.5 * params.backlash_m
    v_max = params.max_line_rate_mps
    tau = params.motor_time_constant_s

    # 1-2. motor speed: exact first-order lag towards the torque-speed equilibrium,
    # then the governor.  The displacement is the exact integral of the lag, bounded by
    # what the governor allows.
    v_target = params.no_load_line_speed_mps * (u - tension / params.stall_line_tension_n)
    decay = math.exp(-dt / tau)
    v0 = state.motor_velocity_mps
    v1 = min(max(v_target + (v0 - v_target) * decay, -v_max), v_max)
    dx = v_target * dt + (v0 - v_target) * tau * (1.0 - decay)
    dx = min(max(dx, -v_max * dt), v_max * dt)

    # 3. backlash: the line follows only once the motor has crossed the play.
    x_line0 = state.position_m
    x_motor = state.motor_position_m + dx
    x_line = x_line0
    if x_motor - x_line > half_play:
        x_line = x_motor - half_play
    elif x_motor - x_line < -half_play:
        x_line = x_motor + half_play

    # 4. end stops: the line stays in [0, stroke]; the motor side within the play of it.
    at_limit = False
    x_line = min(max(x_line, 0.0), stroke)
    if x_motor > x_line + half_play:
        x_motor = x_line + half_play
        at_limit = True
        v1 = min(v1, 0.0)
    elif x_motor < x_line - half_play:
        x_motor = x_line - half_play
        at_limit = True
        v1 = max(v1, 0.0)

    velocity = (x_line - x_line0) / dt
    offset = min(max(x_line - x_motor, -half_play), half_play)
    pot = read_potentiometer_m(x_line, params, rng)
    fault = FAULT_TENSION_ABOVE_STALL if tension > params.stall_line_tension_n else None

    new_state = WinchState(position_m=x_line, velocity_mps=velocity,
                           motor_velocity_mps=v1, backlash_offset_m=offset)
    return new_state, WinchOutput(position_m=x_line, velocity_mps=velocity,
                                  motor_velocity_mps=v1, potentiometer_m=pot,
                                  tension_n=tension, at_stroke_limit=at_limit, fault=fault)
