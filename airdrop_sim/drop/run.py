"""Fly one drop from release to touchdown in one process: the node graph without DDS.

The loop is cut into the stages the nodes run (``airdrop_sim.drop.stages``) and wired
the way the lockstep graph wires them: on each tick (10 ms by default) the dynamics
integrates first and its frame (sensor readings of the tick, truth, dynamic pressure)
is seen by every stage in the same tick; every other output is seen one tick later,
as a message published during tick k is taken by its subscribers on tick k + 1.  So the
chain sensors -> navigation -> guidance -> master -> drive box -> winch -> brakes has the
graph's transport delays (one tick a hop), and ``airdrop-graph --mode lockstep`` lands
where this does.  Guidance runs on the master controller's 4 Hz grid, the master and
the drive boxes every tick, the winches in substeps of at most 5 ms under the load the
load simulator derives from the canopy's dynamic pressure.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import Callable, Optional, Sequence

import numpy as np

from airdrop_gnc.control.ground_command import GroundCommand
from airdrop_sim.drop.gnc_setup import GncConfig, gnc_config
from airdrop_sim.drop.loop import OneProcessLoop, steering_rng  # noqa: F401 (re-export)
from airdrop_sim.drop.summary import drop_summary
from airdrop_sim.drop.vehicle import vehicle_figures
from airdrop_sim.model.params import ModelParams
from airdrop_sim.model.rotations import euler_from_quat
from airdrop_sim.scenario import Scenario

RECORD_PERIOD_S = 0.1
DEFAULT_TICK_S = 0.01


def default_tick_s(step_s: float) -> float:
    """The whole number of physics steps closest to DEFAULT_TICK_S (at least one)."""
    return max(1, round(DEFAULT_TICK_S / step_s)) * step_s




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


def drop_setup(params: ModelParams, scenario: Scenario) -> GncConfig:
    """The GNC configuration of a drop: vehicle figures measured on the model at half
    the release height, turned into mission, guidance, master, navigation parameters."""
    from airdrop_sim.model.simulate import Plant
    plant = Plant.build(params, ground_altitude_m=scenario.drop_zone.ground_altitude_m)
    vehicle = vehicle_figures(plant, scenario.drop_zone.ground_altitude_m
                              + 0.5 * scenario.release.height_m)
    return gnc_config(scenario, vehicle, params.steering)


def run_drop(params: ModelParams, scenario: Scenario, seed: int = 0, *,
             ground_commands: Sequence[TimedGroundCommand] = (),
             tick_s: Optional[float] = None, config: Optional[GncConfig] = None,
             progress: Optional[Callable[[float, float], None]] = None) -> DropResult:
    """Fly ``scenario`` with ``params``; deterministic for a given seed.

    ``ground_commands`` are handed to the radio at ``deliver_at_s``; the master takes
    them on the next tick.  ``config`` overrides the GNC configuration (default
    ``drop_setup``).
    """
    wall0 = time.perf_counter()
    cfg = config if config is not None else drop_setup(params, scenario)
    tick = default_tick_s(params.integration.step_s) if tick_s is None else tick_s
    loop = OneProcessLoop(params, scenario, seed, cfg, tick)
    pending = sorted(ground_commands, key=lambda c: c.deliver_at_s)
    events: list[tuple[float, str]] = []
    phases: list[tuple[float, str, str]] = []
    rec = DropRecord()
    next_record = 0.0
    n_ticks = int(scenario.max_duration_s / loop.dynamics.tick_s)

    def radio(t_s):
        delivered = []
        while pending and pending[0].deliver_at_s <= t_s + 1e-9:
            delivered.append(pending.pop(0).command)
        return delivered

    for k in range(n_ticks + 1):
        r = loop.tick(radio)
        t = r.frame.t_s
        phases.extend((ch.t_s, ch.phase, ch.reason) for ch in r.phase_changes)
        events.extend((t, e) for e in r.events)
        if t >= next_record - 1e-9:
            _record(rec, r.frame, r.nav, r.wind, r.setpoints_m, r.winch, r.guidance)
            next_record += RECORD_PERIOD_S
        if r.frame.touchdown_s is not None:
            break
        if progress is not None and k % 2000 == 0:
            progress(t, loop.dynamics.height_m)
    else:
        raise RuntimeError(f'no touchdown within max_duration_s = {scenario.max_duration_s} s '
                           f'(height left {loop.dynamics.height_m:.1f} m)')
    frame = loop.frame
    summary = _summary(scenario, frame.truth, rec, phases, frame.touchdown_s,
                       time.perf_counter() - wall0)
    counters = (dataclasses.asdict(loop.navigation.counters)
                if loop.navigation.counters is not None else {})
    return DropResult(summary, rec.arrays(), tuple(events), tuple(phases), cfg, counters)


def _record(rec, frame, nav_est, wind_est, setpoints, w_out, cmd):
    truth = frame.truth
    rec.t_s.append(frame.t_s)
    rec.truth_position_ned_m.append(truth.position_ned_m)
    rec.truth_velocity_ned_mps.append(truth.velocity_ned_mps)
    rec.truth_heading_rad.append(euler_from_quat(truth.quat_frd_to_ned)[2])
    nan3 = np.full(3, np.nan)
    rec.nav_position_ned_m.append(nav_est.position_ned_m if nav_est else nan3)
    rec.nav_velocity_ned_mps.append(nav_est.velocity_ned_mps if nav_est else nan3)
    rec.nav_heading_rad.append(nav_est.heading_rad if nav_est else np.nan)
    rec.wind_truth_ned_mps.append(frame.wind_payload_ned_mps)
    rec.wind_estimate_ned_mps.append(wind_est.wind_ned_mps if wind_est else nan3)
    rec.wind_converged.append(bool(wind_est.converged) if wind_est else False)
    rec.brakes.append(frame.brakes)
    rec.line_setpoints_m.append(setpoints if setpoints is not None else (0.0, 0.0))
    rec.line_tension_n.append(w_out.tensions_n)
    rec.phase.append(cmd.phase if cmd else '')


def _summary(scenario: Scenario, truth, rec: DropRecord, phases, touchdown_s, wall_s) -> dict:
    return drop_summary(target_ne_m=scenario.target_ne_m, wind_speed_mps=scenario.wind.speed_mps,
                        wind_from_deg=scenario.wind.from_deg, position_ned_m=truth.position_ned_m,
                        velocity_ned_mps=truth.velocity_ned_mps, track_t_s=rec.t_s,
                        track_velocity_ned_mps=rec.truth_velocity_ned_mps,
                        phases=[(ts, name) for ts, name, _ in phases], touchdown_s=touchdown_s,
                        wall_s=wall_s)
