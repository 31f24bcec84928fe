"""Fly one drop from release to touchdown, every piece at its own rate, in one process.

Per physics step (the preset's integration step): the truth derivative feeds the
sensor suite (IMU 100 Hz, GNSS 5 Hz, baro 25 Hz, magnetometer 50 Hz); navigation fuses
what arrived; the wind estimator follows; guidance runs at the master controller's
4 Hz; the master turns guidance (or a valid ground command) into line-pull set-points;
the drive boxes and winches, loaded by the line tension from the dynamics, move the
lines; their positions are the brake inputs of the next RK4 step.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np

from airdrop_gnc.control.ground_command import GroundCommand
from airdrop_gnc.control.master_controller import master_init, master_step
from airdrop_gnc.guidance.guidance import guidance_init, guidance_step
from airdrop_gnc.navigation.ekf import nav_init, nav_step
from airdrop_gnc.navigation.samples import NavSamples
from airdrop_gnc.navigation.wind import wind_init, wind_inputs_from_nav, wind_step
from airdrop_sim.drop.gnc_setup import GncConfig, gnc_config
from airdrop_sim.drop.release import build_wind, release_state, release_trim
from airdrop_sim.drop.vehicle import vehicle_figures
from airdrop_sim.hardware.steering import steering_initial_state, steering_step
from airdrop_sim.model import packed as pk
from airdrop_sim.model import state as st
from airdrop_sim.model.kinematics import payload_truth
from airdrop_sim.model.params import ModelParams
from airdrop_sim.model.rotations import euler_from_quat
from airdrop_sim.model.simulate import Plant, touchdown_step_s
from airdrop_sim.scenario import Scenario
from airdrop_sim.sensors.suite import initial_suite_state, step_suite

RECORD_PERIOD_S = 0.1


@dataclass(frozen=True)
class TimedGroundCommand:
    """A ground command and the time the radio delivers it to the master controller."""

    deliver_at_s: float
    command: GroundCommand


@dataclass
class DropRecord:
    """Time series at RECORD_PERIOD_S, for tests, plots and analysis (NED, SI)."""

    t_s: list = field(default_factory=list)
    truth_position_ned_m: list = field(default_factory=list)
    truth_velocity_ned_mps: list = field(default_factory=list)
    truth_heading_rad: list = field(default_factory=list)
    nav_position_ned_m: list = field(default_factory=list)
    nav_velocity_ned_mps: list = field(default_factory=list)
    nav_heading_rad: list = field(default_factory=list)
    wind_truth_ned_mps: list = field(default_factory=list)
    wind_estimate_ned_mps: list = field(default_factory=list)
    wind_converged: list = field(default_factory=list)
    brakes: list = field(default_factory=list)
    line_setpoints_m: list = field(default_factory=list)
    line_tension_n: list = field(default_factory=list)
    phase: list = field(default_factory=list)

    def arrays(self) -> dict:
        return {k: np.asarray(v) for k, v in vars(self).items()}


@dataclass(frozen=True)
class DropResult:
    summary: dict
    record: dict
    events: tuple
    phases: tuple
    config: GncConfig
    nav_counters: dict          # samples fused / gated / refused per sensor


def _heading_diff_deg(a_rad: float, b_rad: float) -> float:
    d = (a_rad - b_rad + math.pi) % (2 * math.pi) - math.pi
    return abs(math.degrees(d))


def run_drop(params: ModelParams, scenario: Scenario, seed: int = 0, *,
             ground_commands: Sequence[TimedGroundCommand] = (),
             progress: Optional[Callable[[float, float], None]] = None) -> DropResult:
    """Fly ``scenario`` with ``params``; deterministic for a given seed."""
    wall0 = time.perf_counter()
    plant = Plant.build(params, ground_altitude_m=scenario.drop_zone.ground_altitude_m)
    trim = release_trim(plant, scenario)
    vehicle = vehicle_figures(plant, scenario.drop_zone.ground_altitude_m
                              + 0.5 * scenario.release.height_m)
    cfg = gnc_config(scenario, vehicle, params.steering)
    wind = build_wind(scenario, trim.airspeed_mps, seed)
    x = release_state(plant, scenario, trim)
    x[st.JOINT_VELOCITY_NED] += wind.velocity_ned(0.0, x[st.JOINT_POSITION_NED])

    dt = plant.step_s
    p = plant.packed
    area = params.canopy.area_m2
    ground_alt = scenario.drop_zone.ground_altitude_m
    sensors = initial_suite_state(scenario.sensors, seed)
    steer = steering_initial_state(cfg.steering)
    steer_rng = np.random.default_rng(np.random.SeedSequence(seed).spawn(5)[4])
    master = master_init(cfg.mission, cfg.master, 0.0)
    guidance = guidance_init(cfg.mission, cfg.guidance, 0.0)
    nav_state = None
    nav_est = None
    wind_state = wind_init(cfg.wind, 0.0)
    wind_est = None
    guidance_cmd = None
    next_guidance_s = 0.0
    guidance_period = 1.0 / cfg.master.control_rate_hz
    setpoints = (0.0, 0.0)
    brakes = np.zeros(2)
    pending = sorted(ground_commands, key=lambda c: c.deliver_at_s)
    events: list[tuple[float, str]] = []
    phases: list[tuple[float, str, str]] = []
    rec = DropRecord()
    next_record = 0.0
    touchdown = None
    t = 0.0
    xdot = np.empty(st.STATE_SIZE)
    aux = np.empty(pk.AUX_SIZE)
    stroke = cfg.steering.winch.full_stroke_m
    n_steps = int(scenario.max_duration_s / dt)

    for i in range(n_steps):
        env = plant.env(t, x, wind)
        plant.kernel.rhs_into(x, brakes, env, p, xdot, aux)
        truth = payload_truth(p, t, x, xdot)
        sensors, readings = step_suite(sensors, truth, scenario.sensors,
                                       ground_altitude_m=ground_alt)

        # Navigation: start on the first GNSS fix with a magnetometer sample.
        if nav_state is None:
            fix = next((g for g in readings.gnss if g.fix), None)
            if fix is not None and readings.magnetometer:
                nav_state = nav_init(cfg.nav, fix, readings.magnetometer[-1])
        elif readings.imu or readings.gnss or readings.baro or readings.magnetometer:
            nav_state, nav_est = nav_step(nav_state, NavSamples(
                readings.imu, readings.gnss, readings.baro, readings.magnetometer), cfg.nav)
            if readings.gnss and nav_est.valid:
                wind_state, wind_est = wind_step(wind_state, wind_inputs_from_nav(nav_est),
                                                 cfg.wind, max(0.0, nav_est.t_s - wind_state.t_s))

        if t >= next_guidance_s - 1e-9:
            mission = master.mission
            guidance, guidance_cmd, changes = guidance_step(guidance, nav_est, wind_est,
                                                            mission, cfg.guidance, t)
            for ch in changes:
                phases.append((ch.t_s, ch.phase, ch.reason))
            next_guidance_s += guidance_period

        delivered = []
        while pending and pending[0].deliver_at_s <= t + 1e-9:
            delivered.append(pending.pop(0).command)
        master, out = master_step(master, t, guidance_cmd, nav_est, tuple(delivered),
                                  cfg.master, dt)
        events.extend((t, e) for e in out.events)
        if out.line_pull is not None:
            setpoints = (out.line_pull.left_m, out.line_pull.right_m)

        steer, s_out = steering_step(steer, setpoints, aux[pk.AUX_DYNAMIC_PRESSURE_AT], area,
                                     cfg.steering, dt, steer_rng)
        events.extend((t, e) for e in s_out.events)
        brakes = np.clip(np.asarray(s_out.deflection_fraction, float), 0.0, 1.0)

        if t >= next_record - 1e-9:
            _record(rec, t, truth, nav_est, wind_est, env, brakes, setpoints, s_out,
                    guidance_cmd)
            next_record += RECORD_PERIOD_S

        x_new = plant.kernel.rk4_step(x, brakes, env, p, dt)
        if not math.isfinite(x_new.sum()):
            raise FloatingPointError(f'the dynamics diverged at t = {t:.2f} s')
        if plant.payload_bottom_height_m(x_new) <= 0.0:
            tau = touchdown_step_s(plant, x, brakes, env, dt)
            x = plant.kernel.rk4_step(x, brakes, env, p, tau)
            touchdown = t + tau
            break
        x = x_new
        t = (i + 1) * dt
        if progress is not None and i % 2000 == 0:
            progress(t, -x[st.JOINT_POSITION_NED_AT + 2])

    if touchdown is None:
        raise RuntimeError(f'no touchdown within max_duration_s = {scenario.max_duration_s} s '
                           f'(height left {-x[st.JOINT_POSITION_NED_AT + 2]:.1f} m)')
    plant.kernel.rhs_into(x, brakes, plant.env(touchdown, x, wind), p, xdot, aux)
    truth = payload_truth(p, touchdown, x, xdot)
    summary = _summary(scenario, truth, rec, phases, touchdown, time.perf_counter() - wall0)
    counters = dataclasses.asdict(nav_state.counters) if nav_state is not None else {}
    return DropResult(summary, rec.arrays(), tuple(events), tuple(phases), cfg, counters)


def _record(rec, t, truth, nav_est, wind_est, env, brakes, setpoints, s_out, cmd):
    rec.t_s.append(t)
    rec.truth_position_ned_m.append(truth.position_ned_m)
    rec.truth_velocity_ned_mps.append(truth.velocity_ned_mps)
    rec.truth_heading_rad.append(euler_from_quat(truth.quat_frd_to_ned)[2])
    nan3 = np.full(3, np.nan)
    rec.nav_position_ned_m.append(nav_est.position_ned_m if nav_est else nan3)
    rec.nav_velocity_ned_mps.append(nav_est.velocity_ned_mps if nav_est else nan3)
    rec.nav_heading_rad.append(nav_est.heading_rad if nav_est else np.nan)
    rec.wind_truth_ned_mps.append(env[st.ENV_WIND_PAYLOAD_NED_AT:st.ENV_WIND_PAYLOAD_NED_AT + 3])
    rec.wind_estimate_ned_mps.append(wind_est.wind_ned_mps if wind_est else nan3)
    rec.wind_converged.append(bool(wind_est.converged) if wind_est else False)
    rec.brakes.append(brakes.copy())
    rec.line_setpoints_m.append(setpoints)
    rec.line_tension_n.append(np.asarray(s_out.tensions_n, float))
    rec.phase.append(cmd.phase if cmd else '')


def _summary(scenario: Scenario, truth, rec: DropRecord, phases, touchdown_s, wall_s) -> dict:
    pos = truth.position_ned_m
    target = np.asarray(scenario.target_ne_m)
    vel = truth.velocity_ned_mps
    t = np.asarray(rec.t_s)
    v = np.asarray(rec.truth_velocity_ned_mps)
    tail = t > t[-1] - 3.0
    track = math.atan2(v[tail, 1].mean(), v[tail, 0].mean())
    w = scenario.wind
    into_wind = None
    if w.speed_mps > 0.0:
        into_wind = _heading_diff_deg(track, math.radians(w.from_deg))
    return {
        'miss_m': float(np.hypot(*(pos[:2] - target))),
        'landing_enu_m': [float(pos[1]), float(pos[0])],
        'final_heading_to_wind_deg': into_wind,
        'touchdown_vertical_mps': float(vel[2]),
        'touchdown_horizontal_mps': float(np.hypot(vel[0], vel[1])),
        'flight_time_s': float(touchdown_s),
        'phases': [{'name': name, 'start_s': float(ts)} for ts, name, _ in phases],
        'wall_s': float(wall_s),
    }
