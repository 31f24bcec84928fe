"""Dynamics stage: the 9-DoF model, the wind and the sensor suite, one tick at a time.

``start()`` gives the frame at release (t = 0); each ``advance(line_positions_m)`` holds
the brakes the true line positions give over the tick, integrates the tick's physics
steps (RK4) and samples the sensors at the end of each step, so a frame holds the
readings of (t - tick, t] and the truth at t.  Touchdown is located inside its step and
ends the flight: the last frame is at the touchdown time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airdrop_sim.drop.release import build_wind, release_state, release_trim
from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.kinematics import PayloadTruth, payload_truth
from airdrop_sim.model.params import ModelParams
from airdrop_sim.model.simulate import Plant, touchdown_step_s
from airdrop_sim.scenario import Scenario
from airdrop_sim.sensors.suite import SensorReadings, initial_suite_state, step_suite

__all__ = ['DynamicsFrame', 'DynamicsStage', 'steps_per_tick']


def steps_per_tick(tick_s: float, step_s: float) -> int:
    """Physics steps in one tick; the tick must be a whole number of steps."""
    if not (isinstance(tick_s, (int, float)) and math.isfinite(tick_s) and tick_s > 0.0):
        raise ValueError(f'tick_s must be a positive number of seconds, got {tick_s!r}')
    n = round(tick_s / step_s)
    if n < 1 or abs(n * step_s - tick_s) > 1e-9 * tick_s:
        raise ValueError(f'tick_s = {tick_s} s must be a whole number of physics steps '
                         f'(integration.step_s = {step_s} s)')
    return n


@dataclass(frozen=True)
class DynamicsFrame:
    """What the dynamics publishes for one tick (drop-zone NED, payload FRD, SI).

    Attributes:
        t_s: end of the tick (or the touchdown time) [s].
        imu, gnss, baro, magnetometer: sensor readings of the tick, in time order.
        truth: payload truth at ``t_s``.
        wind_payload_ned_mps: true wind at the payload at ``t_s`` [m/s].
        q_bar_pa: canopy dynamic pressure at ``t_s`` [Pa] (the load simulator's input).
        brakes: the (left, right) deflection fractions held over the tick.
        touchdown_s: the touchdown time if it happened in this tick, else None.
    """

    t_s: float
    imu: tuple
    gnss: tuple
    baro: tuple
    magnetometer: tuple
    truth: PayloadTruth
    wind_payload_ned_mps: np.ndarray
    q_bar_pa: float
    brakes: np.ndarray
    touchdown_s: float | None = None


class DynamicsStage:
    """Owns the simulated time, the state vector, the wind field and the sensors."""

    def __init__(self, params: ModelParams, scenario: Scenario, seed: int, tick_s: float):
        self.params = params
        self.scenario = scenario
        self.plant = Plant.build(params, ground_altitude_m=scenario.drop_zone.ground_altitude_m)
        self.trim = release_trim(self.plant, scenario)
        self.wind = build_wind(scenario, self.trim.airspeed_mps, seed)
        self.steps = steps_per_tick(tick_s, self.plant.step_s)
        self.tick_s = self.steps * self.plant.step_s
        self.x = release_state(self.plant, scenario, self.trim)
        self.x[st.JOINT_VELOCITY_NED] += self.wind.velocity_ned(0.0, self.x[st.JOINT_POSITION_NED])
        self.sensors = initial_suite_state(scenario.sensors, seed)
        self.stroke_m = params.steering.winch.full_stroke_m
        self.step_index = 0
        self.t_s = 0.0
        self.brakes = np.zeros(2)
        self.touchdown_s: float | None = None
        self._xdot = np.empty(st.STATE_SIZE)
        self._aux = np.empty(pk.AUX_SIZE)
        self._env = None
        self._env_of: tuple | None = None     # (state array, time) self._env is of

    @property
    def landed(self) -> bool:
        return self.touchdown_s is not None

    def brakes_from_lines(self, line_positions_m) -> np.ndarray:
        """Deflection fractions (left, right) in [0, 1] from true line pulls [m]."""
        try:
            left, right = (float(v) for v in line_positions_m)
        except (TypeError, ValueError):
            left = right = math.nan
        if not (math.isfinite(left) and math.isfinite(right)):
            raise ValueError(f'line_positions_m must be two finite numbers (left, right) [m], '
                             f'got {line_positions_m!r}')
        stroke = self.stroke_m
        return np.array((min(max(left / stroke, 0.0), 1.0), min(max(right / stroke, 0.0), 1.0)))

    def _env_at(self, t_s: float) -> np.ndarray:
        """The environment of the current state at ``t_s``: the one the last sample
        computed when it was of this very state and time (a step starts where the last
        one was sampled), else a new one."""
        if self._env_of is not None and self._env_of[0] is self.x and self._env_of[1] == t_s:
            return self._env
        self._env = self.plant.env(t_s, self.x, self.wind)
        self._env_of = (self.x, t_s)
        return self._env

    def _sample(self, t_s: float, readings: list) -> PayloadTruth:
        self._env_at(t_s)
        self.plant.kernel.rhs_into(self.x, self.brakes, self._env, self.plant.packed,
                                   self._xdot, self._aux)
        truth = payload_truth(self.plant.packed, t_s, self.x, self._xdot)
        self.sensors, r = step_suite(self.sensors, truth, self.scenario.sensors,
                                     ground_altitude_m=self.scenario.drop_zone.ground_altitude_m)
        readings.append(r)
        return truth

    def _frame(self, truth: PayloadTruth, readings: list) -> DynamicsFrame:
        def gather(kind):
            return tuple(s for r in readings for s in getattr(r, kind))
        env = self._env
        return DynamicsFrame(
            t_s=truth.t_s, imu=gather('imu'), gnss=gather('gnss'), baro=gather('baro'),
            magnetometer=gather('magnetometer'), truth=truth,
            wind_payload_ned_mps=np.array(env[st.ENV_WIND_PAYLOAD_NED_AT:
                                              st.ENV_WIND_PAYLOAD_NED_AT + 3]),
            q_bar_pa=float(self._aux[pk.AUX_DYNAMIC_PRESSURE_AT]), brakes=self.brakes.copy(),
            touchdown_s=self.touchdown_s)

    def start(self) -> DynamicsFrame:
        """The frame at release: truth and the sensors' first samples at t = 0."""
        readings: list[SensorReadings] = []
        truth = self._sample(0.0, readings)
        return self._frame(truth, readings)

    def advance(self, line_positions_m) -> DynamicsFrame:
        """Integrate one tick with the brakes of ``line_positions_m`` held over it.

        Raises:
            RuntimeError: the payload has already landed.
            FloatingPointError: the state became non-finite (names the time).
        """
        if self.landed:
            raise RuntimeError(f'the payload landed at t = {self.touchdown_s:.3f} s')
        self.brakes = self.brakes_from_lines(line_positions_m)
        p = self.plant.packed
        dt = self.plant.step_s
        readings: list[SensorReadings] = []
        truth = None
        for _ in range(self.steps):
            env = self._env_at(self.t_s)
            x_new = self.plant.kernel.rk4_step(self.x, self.brakes, env, p, dt)
            if not math.isfinite(x_new.sum()):
                raise FloatingPointError(f'the dynamics diverged at t = {self.t_s:.2f} s')
            if self.plant.payload_bottom_height_m(x_new) <= 0.0:
                tau = touchdown_step_s(self.plant, self.x, self.brakes, env, dt)
                self.x = self.plant.kernel.rk4_step(self.x, self.brakes, env, p, tau)
                self.touchdown_s = self.t_s + tau
                self.t_s = self.touchdown_s
                truth = self._sample(self.t_s, readings)
                break
            self.x = x_new
            self.step_index += 1
            self.t_s = self.step_index * dt
            truth = self._sample(self.t_s, readings)
        return self._frame(truth, readings)

    @property
    def height_m(self) -> float:
        """Height of the confluence point above the drop zone [m]."""
        return float(-self.x[st.JOINT_POSITION_NED_AT + 2])
