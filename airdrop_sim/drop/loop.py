"""The stages wired the way the lockstep graph wires them, in one process.

On each tick the dynamics integrates first and its frame (sensor readings of the tick,
truth, dynamic pressure) is seen by every stage in the same tick; every other output is
seen one tick later, as a message published during tick k is taken by its subscribers on
tick k + 1.  ``airdrop-graph --mode lockstep`` runs the same stages with the same delays.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airdrop_gnc.control.ground_command import GroundCommand
from airdrop_gnc.navigation.samples import NavSamples
from airdrop_sim.drop.gnc_setup import GncConfig
from airdrop_sim.drop.stages.actuator import ActuatorStage
from airdrop_sim.drop.stages.dynamics import DynamicsFrame, DynamicsStage
from airdrop_sim.drop.stages.guidance import GuidanceStage
from airdrop_sim.drop.stages.master import MasterStage
from airdrop_sim.drop.stages.navigation import NavigationStage
from airdrop_sim.drop.stages.winch import WinchStage
from airdrop_sim.model.params import ModelParams
from airdrop_sim.scenario import Scenario

__all__ = ['OneProcessLoop', 'TickReport', 'steering_rng']


def steering_rng(seed: int) -> np.random.Generator:
    """The potentiometer-noise stream of the winches for a drop seed."""
    return np.random.default_rng(np.random.SeedSequence(seed).spawn(5)[4])


@dataclass(frozen=True)
class TickReport:
    """One tick: the dynamics frame, what the links carry after it, and the events."""

    frame: DynamicsFrame
    nav: object
    wind: object
    guidance: object
    setpoints_m: tuple | None
    winch: object
    phase_changes: tuple
    events: tuple


class OneProcessLoop:
    def __init__(self, params: ModelParams, scenario: Scenario, seed: int, cfg: GncConfig,
                 tick_s: float):
        self.dynamics = DynamicsStage(params, scenario, seed, tick_s)
        tick = self.dynamics.tick_s
        self.navigation = NavigationStage(cfg.nav, cfg.wind)
        self.guidance = GuidanceStage(cfg.mission, cfg.guidance, cfg.master.control_rate_hz)
        self.master = MasterStage(cfg.mission, cfg.master, tick)
        self.actuator = ActuatorStage(cfg.steering.drive, tick)
        self.winch = WinchStage(cfg.steering, params.canopy.area_m2, tick, steering_rng(seed))
        # the latest message on each link, as its subscribers see it on the next tick
        self.nav_msg = self.wind_msg = self.guidance_msg = self.setpoint_msg = None
        self.mission_msg = cfg.mission
        self.uplink: list[GroundCommand] = []
        self.winch_msg = self.winch.initial_output()
        self.motor_msg = np.zeros(2)
        self.frame: DynamicsFrame | None = None

    def tick(self, radio=None) -> TickReport:
        """Advance one tick (the first one is the release frame).  ``radio(t_s)`` gives the
        ground commands the radio hands over at this tick's time; the master takes them
        on the next tick."""
        if self.frame is None:
            frame = self.dynamics.start()
        else:
            frame = self.dynamics.advance(self.winch_msg.positions_m)
        self.frame = frame
        t = frame.t_s
        nav_out = self.navigation.on_tick(NavSamples(frame.imu, frame.gnss, frame.baro,
                                                     frame.magnetometer))
        g_cmd, changes = self.guidance.on_tick(t, self.nav_msg, self.wind_msg, self.mission_msg)
        m_out = self.master.on_tick(t, self.guidance_msg, self.nav_msg, tuple(self.uplink))
        a_out = self.actuator.on_tick(self.setpoint_msg, self.winch_msg.potentiometer_m)
        w_out = self.winch.on_tick(self.motor_msg, frame.q_bar_pa)

        # what this tick published
        if nav_out.nav is not None and nav_out.nav.valid:    # only valid ones are published
            self.nav_msg = nav_out.nav
        if nav_out.wind is not None:
            self.wind_msg = nav_out.wind
        if g_cmd is not None:
            self.guidance_msg = g_cmd
        if m_out.line_pull is not None:
            self.setpoint_msg = (m_out.line_pull.left_m, m_out.line_pull.right_m)
        self.mission_msg = m_out.mission
        self.uplink = list(radio(t)) if radio is not None else []
        self.motor_msg = a_out.commands
        self.winch_msg = w_out
        return TickReport(frame, self.nav_msg, self.wind_msg, self.guidance_msg,
                          self.setpoint_msg, w_out, tuple(changes),
                          m_out.events + a_out.events + w_out.events)
