"""Guidance stage: the guidance law on the master controller's control grid (4 Hz)."""

from __future__ import annotations

from airdrop_gnc.guidance.command import GuidanceCommand, PhaseChange
from airdrop_gnc.guidance.guidance import guidance_init, guidance_step
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.guidance.params import GuidanceParams
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate

__all__ = ['GuidanceStage']

# An estimate older than this is not flown on: guidance holds (wings level, last brake)
# until navigation is back, and says so in its status.
NAV_TIMEOUT_S = 0.5


class GuidanceStage:
    def __init__(self, mission: Mission, params: GuidanceParams, rate_hz: float,
                 nav_timeout_s: float = NAV_TIMEOUT_S):
        if not rate_hz > 0.0:
            raise ValueError(f'rate_hz must be > 0, got {rate_hz!r}')
        self.params = params
        self.period_s = 1.0 / rate_hz
        self.nav_timeout_s = nav_timeout_s
        self.state = guidance_init(mission, params, 0.0)
        self.next_s = 0.0

    @property
    def status(self) -> str:
        return self.state.status

    def on_tick(self, t_s: float, nav: NavEstimate | None, wind: WindEstimate | None,
                mission: Mission) -> tuple[GuidanceCommand | None, tuple[PhaseChange, ...]]:
        """The command when the control grid says so (else None), and phase changes."""
        if t_s < self.next_s - 1e-9:
            return None, ()
        self.next_s += self.period_s
        if nav is not None and t_s - nav.t_s > self.nav_timeout_s:
            nav = None
        self.state, cmd, changes = guidance_step(self.state, nav, wind, mission,
                                                 self.params, t_s)
        return cmd, changes
