"""A 3-DoF kinematic parafoil and a closed loop around the guidance, for the tests.

Not a test module (no ``test_`` prefix, not collected): the test files load it by path
with ``load()`` below copied into them, since the test tree has no packages.

Plant state: position NED [m], heading [rad], turn rate [rad/s], symmetric brake.
* turn rate follows the demand (clamped to the plant's own limit) through a first-order
  lag ``turn_lag_s``;
* brake follows the demand through a first-order lag ``brake_lag_s``;
* horizontal velocity = airspeed(brake) (cos psi, sin psi) + wind(height);
* sink = sink(brake) + gust_down(t) (an optional vertical gust, + down);
  airspeed(b) = V (1 + a b), sink(b) = s (1 + c b).
Exact discretisation of the lags, midpoint rule for position.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from airdrop_gnc.guidance import (GuidanceParams, Mission, guidance_init, guidance_step)
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate


@dataclass(frozen=True)
class Canopy3Dof:
    airspeed_mps: float
    sink_rate_mps: float
    max_turn_rate_radps: float
    turn_lag_s: float = 1.5
    brake_lag_s: float = 0.5
    airspeed_change_full_brake: float = -0.30
    sink_change_full_brake: float = 0.10

    def airspeed_at(self, b):
        return self.airspeed_mps * (1.0 + self.airspeed_change_full_brake * b)

    def sink_at(self, b):
        return self.sink_rate_mps * (1.0 + self.sink_change_full_brake * b)


GPDAS = Canopy3Dof(airspeed_mps=15.7, sink_rate_mps=3.74, max_turn_rate_radps=0.12,
                   turn_lag_s=2.0, brake_lag_s=0.5)
SNOWFLAKE = Canopy3Dof(airspeed_mps=8.8, sink_rate_mps=4.45, max_turn_rate_radps=0.4,
                       turn_lag_s=1.0, brake_lag_s=0.5)


def guidance_params_for(plant: Canopy3Dof, **overrides) -> GuidanceParams:
    """Guidance figures as a caller would give them for this vehicle."""
    kw = dict(airspeed_mps=plant.airspeed_mps, sink_rate_mps=plant.sink_rate_mps,
              max_turn_rate_radps=plant.max_turn_rate_radps,
              turn_rate_limit_radps=plant.max_turn_rate_radps,
              airspeed_change_full_brake=plant.airspeed_change_full_brake,
              sink_change_full_brake=plant.sink_change_full_brake,
              brake_lag_s=plant.brake_lag_s,
              heading_gain_per_s=0.6 / plant.turn_lag_s)
    kw.update(overrides)
    return GuidanceParams(**kw)


def vertical_gust(seed: int, sigma_mps: float = 1.5, tau_s: float = 20.0,
                  dt_s: float = 0.05, t_max_s: float = 2000.0):
    """A seeded first-order Gauss-Markov vertical gust for ``fly(gust_down=...)`` [m/s,
    + down]: by default sigma 1.5 m/s and 20 s correlation, what the 9-DoF drops
    measure in moderate turbulence."""
    rng = np.random.default_rng(seed)
    n = int(t_max_s / dt_s)
    a = math.exp(-dt_s / tau_s)
    w = np.empty(n)
    w[0] = sigma_mps * rng.standard_normal()
    noise = sigma_mps * math.sqrt(1.0 - a * a) * rng.standard_normal(n)
    for i in range(1, n):
        w[i] = a * w[i - 1] + noise[i]
    return lambda t: float(w[min(int(t / dt_s), n - 1)])


def steady_wind(wind_ne_mps):
    wn, we = wind_ne_mps
    return lambda height_m: (wn, we)


@dataclass
class Flight:
    landed: bool = False
    touchdown_ne_m: tuple[float, float] | None = None
    touchdown_t_s: float | None = None
    touchdown_heading_rad: float | None = None
    touchdown_vertical_speed_mps: float | None = None
    changes: list = field(default_factory=list)         # PhaseChange
    change_states: list = field(default_factory=list)   # GuidanceState after each change
    change_heights_m: list = field(default_factory=list)
    commands: list = field(default_factory=list)
    statuses: list = field(default_factory=list)
    states: list = field(default_factory=list)          # GuidanceState after each step
    heights_m: list = field(default_factory=list)       # true height at each step
    positions_ne_m: list = field(default_factory=list)  # true position at each step

    def miss_m(self, target_ne_m) -> float:
        return math.hypot(self.touchdown_ne_m[0] - target_ne_m[0],
                          self.touchdown_ne_m[1] - target_ne_m[1])

    @property
    def phases(self) -> list[str]:
        return [c.phase for c in self.changes]


def _nav(t, x, vel):
    n, e, d, psi, r, _ = x
    return NavEstimate(t_s=t, position_ned_m=np.array([n, e, d]),
                       velocity_ned_mps=np.array(vel),
                       quat_frd_to_ned=np.array([math.cos(psi / 2), 0.0, 0.0, math.sin(psi / 2)]),
                       rates_frd_radps=np.array([0.0, 0.0, r]), heading_rad=psi,
                       covariance=np.eye(9))


def fly(plant: Canopy3Dof, params: GuidanceParams, mission: Mission, start_ne_m,
        start_height_m: float, start_heading_rad: float, wind=steady_wind((0.0, 0.0)),
        dt_s: float = 0.05, guidance_period_s: float = 0.25, t_max_s: float = 2000.0,
        mission_at=None, nav_fault=None, wind_converged_after_s: float = 0.0,
        nav_noise=None, gust_down=None) -> Flight:
    """Fly one drop.  ``mission_at(t) -> Mission`` switches missions in flight;
    ``nav_fault(t, nav) -> nav`` corrupts the navigation input; ``nav_noise(rng)``;
    ``gust_down(t) -> m/s`` a vertical gust (+ down) added to the sink."""
    x = [start_ne_m[0], start_ne_m[1], -start_height_m, start_heading_rad, 0.0, 0.0]
    flight = Flight()
    gstate = guidance_init(mission, params, 0.0)
    cmd_turn, cmd_brake = 0.0, 0.0
    steps_per_guidance = max(1, int(round(guidance_period_s / dt_s)))
    a_turn = 1.0 - math.exp(-dt_s / plant.turn_lag_s)
    a_brake = 1.0 - math.exp(-dt_s / plant.brake_lag_s)
    k = 0
    t = 0.0

    def gust(t_now):
        return 0.0 if gust_down is None else gust_down(t_now)

    def velocity(xs, t_now):
        v = plant.airspeed_at(xs[5])
        wn, we = wind(-xs[2])
        return [v * math.cos(xs[3]) + wn, v * math.sin(xs[3]) + we,
                plant.sink_at(xs[5]) + gust(t_now)]

    def guide(t_now, xs):
        nonlocal gstate, cmd_turn, cmd_brake
        m = mission_at(t_now) if mission_at else mission
        nav = _nav(t_now, xs, velocity(xs, t_now))
        if nav_fault is not None:
            nav = nav_fault(t_now, nav)
        wn, we = wind(-xs[2])
        wind_est = WindEstimate(t_s=t_now, wind_ned_mps=np.array([wn, we, 0.0]),
                                airspeed_mps=plant.airspeed_at(xs[5]),
                                covariance=np.eye(3) * 0.1,
                                converged=t_now >= wind_converged_after_s)
        gstate, command, changes = guidance_step(gstate, nav, wind_est, m, params, t_now)
        flight.commands.append(command)
        flight.statuses.append(gstate.status)
        flight.states.append(gstate)
        flight.heights_m.append(-xs[2])
        flight.positions_ne_m.append((xs[0], xs[1]))
        for c in changes:
            flight.changes.append(c)
            flight.change_states.append(gstate)
            flight.change_heights_m.append(-xs[2])
        cmd_turn, cmd_brake = command.turn_rate_demand_radps, command.brake_sym

    while t < t_max_s:
        if k % steps_per_guidance == 0:
            guide(t, x)
        n, e, d, psi, r, b = x
        r_cmd = max(-plant.max_turn_rate_radps, min(plant.max_turn_rate_radps, cmd_turn))
        r_new = r + (r_cmd - r) * a_turn
        b_new = b + (max(0.0, min(1.0, cmd_brake)) - b) * a_brake
        psi_mid = psi + 0.5 * (r + r_new) * dt_s * 0.5
        b_mid = 0.5 * (b + b_new)
        v = plant.airspeed_at(b_mid)
        wn, we = wind(-d)
        n_new = n + (v * math.cos(psi_mid) + wn) * dt_s
        e_new = e + (v * math.sin(psi_mid) + we) * dt_s
        d_new = d + (plant.sink_at(b_mid) + gust(t + 0.5 * dt_s)) * dt_s
        psi_new = psi + 0.5 * (r + r_new) * dt_s
        t += dt_s
        k += 1
        if d_new >= 0.0:
            frac = -d / (d_new - d) if d_new != d else 1.0
            x = [n + frac * (n_new - n), e + frac * (e_new - e), 0.0,
                 psi + frac * (psi_new - psi), r_new, b_new]
            flight.landed = True
            flight.touchdown_ne_m = (x[0], x[1])
            flight.touchdown_t_s = t - dt_s + frac * dt_s
            flight.touchdown_heading_rad = x[3]
            flight.touchdown_vertical_speed_mps = plant.sink_at(b_new)
            guide(flight.touchdown_t_s, x)     # guidance sees the vehicle on the ground
            break
        x = [n_new, e_new, d_new, psi_new, r_new, b_new]
    return flight
