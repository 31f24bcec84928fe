"""Turn-rate controller: asymmetric brake from a turn-rate demand (and a heading hold).

Sign convention (the dynamics model's, ``airdrop_sim.model.params``): turn rate is the
NED yaw rate, positive clockwise seen from above (a right turn); the asymmetric brake
``delta_a = right - left`` as a fraction of the full stroke, positive = right brake,
which turns the canopy right.

Control law, per call of length ``dt`` (a pure function; no clock inside)::

    demand  = clip(demand_radps, +-turn_rate_limit_radps)
    e       = demand - measured                                   [rad/s]
    I      += ki_per_s * (r_ref - measured) * dt   (conditional, clamped; see below)
    delta_a = clip((demand + kp * e + I) / K, +-lim),    K = turn_rate_per_delta_a_radps
    lim     = min(delta_a_nominal, delta_a_max)  if |demand| <= nominal_turn_rate_radps (> 0)
              delta_a_max                         otherwise
    r_ref   = p * r_ref + (1 - p) * demand,  p = a - (1 - a) kp,  a = exp(-dt / tau)

``r_ref`` is the reference model's prediction of the next measurement.

Feed-forward ``demand / K`` uses the nominal steady turn rate per unit asymmetric brake;
the proportional term acts on the turn-rate error in turn-rate units and is divided by
the same ``K``, so ``kp`` [-] and ``ki_per_s`` [1/s] are vehicle independent.  On a
first-order yaw-rate plant ``r' = (K delta_a - r) / tau`` with the nominal ``K`` and
``tau = yaw_time_constant_s`` the feed-forward + P loop is first order with the
(discrete, zero-order-hold) pole ``p`` above: time constant ``tau / (1 + kp)`` when
``dt << tau``.

The integrator does not integrate the raw error but the gap between the measured rate
and that nominal closed-loop response ``r_ref`` (a reference model).  With a right
model the gap is zero and the integrator stays at zero, so the step response does not
overshoot by the area of the transient (a plain PI on ``e`` with the same gains
overshoots ~16 % on that plant, tau 1 s at 4 Hz); with a wrong ``K`` or a steady yaw
disturbance it learns the correction.  Once
``r_ref`` has converged, ``r_ref - measured = e``: zero steady-state error as for a PI.

Figures for ``K``: about 0.08-0.14 rad/s per unit delta_a for a GPDAS-class cargo canopy
(the gpdas preset's ``c_yaw_brake_asym`` 0.02, also used by cimsa_p1, is sized for
~8 deg/s = 0.14 rad/s at full asymmetric brake, the X-38 class limit in notes-gnc 4),
about 0.45 for the Snowflake PADS; real 2.3 m canopy logs show 5-11 deg/s in turns.  A demand above ``K * delta_a_max`` cannot
be flown: the output saturates.

The stroke beyond ``delta_a_nominal`` is a reserve: demands within
``nominal_turn_rate_radps`` (the rate plans are laid out on) are flown on at most
``delta_a_nominal``, so the loops flying those plans behave as if the stroke ended there;
a demand beyond that rate (a heading loop against a gust) may use up to ``delta_a_max``.

Anti-windup: while the output is saturated the reference model restarts from the
measured rate and predicts the nominal plant under the saturated output (the plant
cannot follow the closed-loop model then), and the integrator is frozen whenever the
output is saturated and integrating would drive it further in; it is also clamped to
the full authority ``|I| <= K * delta_a_max``.  After a long saturated stretch the
output leaves the limit as soon as the demand falls within reach.

Without a measurement (``measured_radps=None``: navigation lost) the controller runs
feed-forward plus the held integrator, and the reference model follows the demand.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

from airdrop_sim.params_io import spec, validate

from airdrop_sim import checks as _checks

__all__ = ['TurnControllerParams', 'TurnControllerState', 'turn_init', 'turn_step',
           'heading_hold_demand_radps', 'yaw_rate_ned_radps']


def _f(default, **kw):
    return field(default=default, metadata=spec(**kw))


@dataclass(frozen=True)
class TurnControllerParams:
    """Turn-rate controller parameters (defaults: a GPDAS / CIMSA P1 class cargo canopy).

    * ``turn_rate_per_delta_a_radps`` 0.12: nominal steady turn rate per unit asymmetric
      brake [rad/s], mid of the 0.08-0.14 cargo-canopy range (Snowflake: ~0.45).
    * ``yaw_time_constant_s`` 1.0: nominal first-order time constant of the yaw rate
      response to delta_a, for the reference model.
    * ``kp`` 1.0 and ``ki_per_s`` 1.0: on a first-order yaw plant with tau = 1 s at 4 Hz
      a 0.1 rad/s step settles within 5 % in 1.5 s with the exact gain (0.12), in
      < 3 s with the plant gain 12-17 % off either way and < 4 s if the plant lag is
      also 1.5 s; overshoot < 5 %.  kp * K_true / K < 3 keeps the 4 Hz loop damped.
    * ``delta_a_max`` 1.0: full differential stroke; the allocator then raises the
      symmetric brake as needed (``allocation``).
    * ``delta_a_nominal`` 1.0 and ``nominal_turn_rate_radps`` 0: the limit for demands
      within that rate (0: none, ``delta_a_max`` always).
    * ``turn_rate_limit_radps`` 0.14 (8 deg/s): demands are clipped to this.
    * ``heading_gain_per_s`` 0.3: heading hold, turn-rate demand per rad of heading error.
    """

    turn_rate_per_delta_a_radps: float = _f(0.12, gt=0.0, le=5.0,
                                           doc='nominal steady turn rate per unit delta_a')
    yaw_time_constant_s: float = _f(1.0, gt=0.0, le=30.0,
                                    doc='nominal yaw-rate lag, for the reference model')
    kp: float = _f(1.0, ge=0.0, le=20.0, doc='proportional gain on the turn-rate error')
    ki_per_s: float = _f(1.0, ge=0.0, le=20.0, doc='integral gain (reference-model error)')
    delta_a_max: float = _f(1.0, gt=0.0, le=1.0, doc='asymmetric brake limit, fraction')
    delta_a_nominal: float = _f(1.0, gt=0.0, le=1.0,
                                doc='asymmetric brake limit for demands within '
                                    'nominal_turn_rate_radps (delta_a_max if smaller)')
    nominal_turn_rate_radps: float = _f(0.0, ge=0.0, le=5.0,
                                        doc='demands up to this are flown on at most '
                                            'delta_a_nominal [rad/s]')
    turn_rate_limit_radps: float = _f(0.14, gt=0.0, le=5.0, doc='demand limit')
    heading_gain_per_s: float = _f(0.3, gt=0.0, le=10.0, doc='heading hold gain')
    measurement_filter_s: float = _f(1.0, ge=0.0, le=10.0,
                                     doc='low-pass time constant on the measured yaw rate')

    def __post_init__(self) -> None:
        validate(self)


@dataclass(frozen=True)
class TurnControllerState:
    """Integrator [rad/s, turn-rate units], reference model [rad/s], last output."""

    integral_radps: float = 0.0
    reference_radps: float = 0.0
    delta_a: float = 0.0
    saturated: bool = False


def turn_init() -> TurnControllerState:
    return TurnControllerState()


def turn_step(state: TurnControllerState, demand_radps: float,
              measured_radps: float | None, params: TurnControllerParams, dt: float
              ) -> tuple[TurnControllerState, float]:
    """One controller update.

    Args:
        state: integrator, reference model and last output.
        demand_radps: turn-rate demand [rad/s], NED yaw rate, + right turn.
        measured_radps: measured NED yaw rate [rad/s], or None when there is none
            (feed-forward plus the held integrator).
        params: gains and limits.
        dt: time since the previous update [s], > 0.

    Returns:
        (new state, delta_a) with delta_a in [-delta_a_max, delta_a_max], + right brake.

    Raises:
        ValueError naming the input if an input is not finite (None is allowed for
        measured_radps), or dt <= 0.
    """
    owner = 'turn_step'
    demand = _checks.finite(owner, 'demand_radps', demand_radps)
    measured = None if measured_radps is None else _checks.finite(
        owner, 'measured_radps', measured_radps)
    dt = _checks.time_step(owner, dt)
    k = params.turn_rate_per_delta_a_radps
    demand = _checks.clip(demand, -params.turn_rate_limit_radps, params.turn_rate_limit_radps)
    nominal_rate = params.nominal_turn_rate_radps
    nominal = 0.0 < nominal_rate and abs(demand) <= nominal_rate
    lim = min(params.delta_a_nominal, params.delta_a_max) if nominal else params.delta_a_max
    i_max = k * lim
    held = _checks.clip(state.integral_radps, -i_max, i_max)

    if measured is None:
        raw = (demand + held) / k
        delta_a = _checks.clip(raw, -lim, lim)
        return TurnControllerState(held, demand, delta_a, abs(raw) > lim), delta_a

    error = demand - measured
    model_error = state.reference_radps - measured      # the model's prediction of now
    base = demand + params.kp * error

    integral = _checks.clip(held + params.ki_per_s * model_error * dt, -i_max, i_max)
    raw = (base + integral) / k
    if (raw > lim and model_error > 0.0) or (raw < -lim and model_error < 0.0):
        integral = held
        raw = (base + integral) / k
    delta_a = _checks.clip(raw, -lim, lim)
    saturated = abs(raw) > lim
    # Predict the next measurement: the nominal closed loop, or, while saturated, the
    # nominal plant from the measured rate under the output it really gets.
    a = math.exp(-dt / params.yaw_time_constant_s)
    if saturated:
        reference = a * measured + (1.0 - a) * k * delta_a
    else:
        pole = max(0.0, a - (1.0 - a) * params.kp)
        reference = pole * state.reference_radps + (1.0 - pole) * demand
    return TurnControllerState(integral, reference, delta_a, saturated), delta_a


def heading_hold_demand_radps(heading_demand_rad: float, heading_rad: float,
                              params: TurnControllerParams) -> float:
    """Turn-rate demand [rad/s] that steers ``heading_rad`` to ``heading_demand_rad``.

    Both headings clockwise from north [rad]; the error is wrapped to [-pi, pi) so the
    shorter way round is taken, and the demand is clipped to the turn-rate limit.
    """
    owner = 'heading_hold_demand_radps'
    target = _checks.finite(owner, 'heading_demand_rad', heading_demand_rad)
    heading = _checks.finite(owner, 'heading_rad', heading_rad)
    rate = params.heading_gain_per_s * _checks.wrap_pi(target - heading)
    return _checks.clip(rate, -params.turn_rate_limit_radps, params.turn_rate_limit_radps)


def yaw_rate_ned_radps(quat_frd_to_ned, rates_frd_radps, min_cos_pitch: float = 1e-3
                       ) -> float | None:
    """NED yaw rate d(psi)/dt [rad/s] from the attitude and the body rates (p, q, r).

    ``psi_dot = (q sin(phi) + r cos(phi)) / cos(theta)`` with ZYX Euler angles of the
    scalar-first quaternion (body FRD -> NED).  Returns None when an input is not
    finite, the quaternion is degenerate or the pitch is within ``acos(min_cos_pitch)``
    of +-90 deg, where the yaw rate is undefined.
    """
    try:
        w, x, y, z = (float(c) for c in quat_frd_to_ned)
        p, q, r = (float(c) for c in rates_frd_radps)
    except (TypeError, ValueError):
        return None
    values = (w, x, y, z, p, q, r)
    if not all(math.isfinite(v) for v in values):
        return None
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if norm < 1e-9:
        return None
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    roll = math.atan2(2.0 * (w * x + y * z), 1.0 - 2.0 * (x * x + y * y))
    sin_pitch = _checks.clip(2.0 * (w * y - z * x), -1.0, 1.0)
    cos_pitch = math.sqrt(1.0 - sin_pitch * sin_pitch)
    if cos_pitch < min_cos_pitch:
        return None
    return (q * math.sin(roll) + r * math.cos(roll)) / cos_pitch

