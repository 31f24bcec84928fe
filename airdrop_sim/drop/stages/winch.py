"""Winch stage: both winches (motor, capstan, potentiometer) under the simulated line load.

The load simulator of seed 002 section 4.3.2 step 4 lives here: each side's line tension
comes from the canopy dynamic pressure the dynamics reports and that side's deflection.
The motor commands are held over the tick; the winches run in substeps of at most
``substep_max_s``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from airdrop_sim.hardware.line_load import line_tension_n
from airdrop_sim.hardware.steering import SIDES, SteeringParams
from airdrop_sim.hardware.winch import read_potentiometer_m, winch_initial_state, winch_step

__all__ = ['WinchOutput', 'WinchStage']


@dataclass(frozen=True)
class WinchOutput:
    """Both sides at the end of the tick (index 0 left, 1 right), SI.

    ``positions_m`` is the true line pull (what the canopy feels); ``potentiometer_m``
    what the drive boxes read; ``events`` the conditions that began this tick.
    """

    positions_m: np.ndarray
    velocities_mps: np.ndarray
    potentiometer_m: np.ndarray
    tensions_n: np.ndarray
    at_stroke_limit: np.ndarray
    events: tuple[str, ...]


class WinchStage:
    def __init__(self, params: SteeringParams, canopy_area_m2: float, tick_s: float,
                 rng: np.random.Generator):
        self.params = params
        self.area_m2 = canopy_area_m2
        self.tick_s = tick_s
        self.rng = rng
        self.winches = [winch_initial_state(params.winch, 0.0) for _ in SIDES]
        self.potentiometer_m = np.array([read_potentiometer_m(w.position_m, params.winch, None)
                                         for w in self.winches])
        self._active: frozenset = frozenset()

    def initial_output(self) -> WinchOutput:
        """The state before the first tick (lines slack at zero pull)."""
        w = self.winches
        return WinchOutput(np.array([x.position_m for x in w]), np.zeros(2),
                           self.potentiometer_m.copy(), np.zeros(2), np.zeros(2, bool), ())

    def on_tick(self, commands, q_bar_pa: float) -> WinchOutput:
        """Advance both winches one tick under the motor ``commands`` (left, right)."""
        q_bar = float(q_bar_pa)
        if not (math.isfinite(q_bar) and q_bar >= 0.0):
            raise ValueError(f'q_bar_pa must be a finite dynamic pressure >= 0, got {q_bar_pa!r}')
        n_sub = max(1, math.ceil(self.tick_s / self.params.substep_max_s - 1e-9))
        h = self.tick_s / n_sub
        stroke = self.params.winch.full_stroke_m
        seen = set()
        last = [None, None]
        for _ in range(n_sub):
            for i, side in enumerate(SIDES):
                command = float(commands[i])
                if not math.isfinite(command):
                    command = 0.0      # a dead or corrupt drive link: the motor coasts
                    seen.add(f'{side}_command_not_finite')
                tension = line_tension_n(q_bar, self.area_m2, self.winches[i].position_m / stroke,
                                         self.params.line_load)
                self.winches[i], w = winch_step(self.winches[i], command, tension,
                                                self.params.winch, h, self.rng)
                last[i] = w
                if w.at_stroke_limit:
                    seen.add(f'{side}_' + ('stroke_limit' if w.position_m >= stroke
                                           else 'zero_stop'))
                if w.fault:
                    seen.add(f'{side}_{w.fault}')
        events = tuple(sorted(seen - self._active))
        self._active = frozenset(seen)
        self.potentiometer_m = np.array([w.potentiometer_m for w in last])
        return WinchOutput(np.array([w.position_m for w in last]),
                           np.array([w.velocity_mps for w in last]),
                           self.potentiometer_m.copy(), np.array([w.tension_n for w in last]),
                           np.array([w.at_stroke_limit for w in last]), events)
