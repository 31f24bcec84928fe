"""Master-controller stage: mission, arbitration and the 4 Hz control quantity."""

from __future__ import annotations

from airdrop_gnc.control.ground_command import GroundCommand
from airdrop_gnc.control.master_controller import (MasterOutput, MasterParams, master_init,
                                                   master_step)
from airdrop_gnc.guidance.command import GuidanceCommand
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.navigation.estimate import NavEstimate

__all__ = ['MasterStage']


class MasterStage:
    def __init__(self, mission: Mission, params: MasterParams, tick_s: float):
        self.params = params
        self.tick_s = tick_s
        self.state = master_init(mission, params, 0.0)
        self._last_t_s: float | None = None

    @property
    def mission(self) -> Mission:
        return self.state.mission

    def on_tick(self, t_s: float, guidance: GuidanceCommand | None, nav: NavEstimate | None,
                ground: tuple[GroundCommand, ...] = ()) -> MasterOutput:
        """One call covering the time since the previous one (a tick; the first covers
        one tick); ``output.line_pull`` is set only on the control grid."""
        dt = self.tick_s if self._last_t_s is None else t_s - self._last_t_s
        self.state, out = master_step(self.state, t_s, guidance, nav, tuple(ground),
                                      self.params, dt)
        self._last_t_s = t_s
        return out
