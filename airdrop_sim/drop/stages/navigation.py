"""Navigation stage: the error-state EKF and the wind filter over one tick's samples."""

from __future__ import annotations

from dataclasses import dataclass

from airdrop_gnc.navigation.ekf import NavParams, nav_init, nav_step
from airdrop_gnc.navigation.estimate import NavEstimate, WindEstimate
from airdrop_gnc.navigation.samples import NavSamples
from airdrop_gnc.navigation.wind import WindParams, wind_init, wind_inputs_from_nav, wind_step

__all__ = ['NavigationOutput', 'NavigationStage']


@dataclass(frozen=True)
class NavigationOutput:
    """What the stage publishes on a tick: the estimate once the filter runs (None before
    its first GNSS fix with a magnetometer sample), the wind estimate when it changed."""

    nav: NavEstimate | None
    wind: WindEstimate | None


class NavigationStage:
    def __init__(self, nav_params: NavParams, wind_params: WindParams):
        self.nav_params = nav_params
        self.wind_params = wind_params
        self.nav_state = None
        self.wind_state = wind_init(wind_params, 0.0)

    @property
    def counters(self):
        return None if self.nav_state is None else self.nav_state.counters

    def on_tick(self, samples: NavSamples) -> NavigationOutput:
        """Fuse the samples that arrived since the last tick (any order within a kind)."""
        if self.nav_state is None:
            fix = next((g for g in samples.gnss if g.fix), None)
            if fix is not None and samples.mag:
                self.nav_state = nav_init(self.nav_params, fix, samples.mag[-1])
            return NavigationOutput(None, None)
        if not (samples.imu or samples.gnss or samples.baro or samples.mag):
            return NavigationOutput(None, None)
        self.nav_state, est = nav_step(self.nav_state, samples, self.nav_params)
        wind = None
        if samples.gnss and est.valid:
            self.wind_state, wind = wind_step(
                self.wind_state, wind_inputs_from_nav(est), self.wind_params,
                max(0.0, est.t_s - self.wind_state.t_s))
        return NavigationOutput(est, wind)
