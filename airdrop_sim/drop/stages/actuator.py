"""Actuator stage: the two motor drive boxes (position loop on the potentiometers)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from airdrop_sim.hardware.drive_box import DriveBoxParams, drive_initial_state, drive_step
from airdrop_sim.hardware.steering import SIDES

__all__ = ['ActuatorOutput', 'ActuatorStage']


@dataclass(frozen=True)
class ActuatorOutput:
    """Motor drive fractions (left, right) in [-1, 1], the setpoints used [m], the
    position errors [m] and the conditions that began this tick (``'left_...'``)."""

    commands: np.ndarray
    setpoints_m: np.ndarray
    errors_m: np.ndarray
    events: tuple[str, ...]


class ActuatorStage:
    def __init__(self, params: DriveBoxParams, tick_s: float):
        self.params = params
        self.tick_s = tick_s
        self.drives = [drive_initial_state(params, 0.0) for _ in SIDES]
        self.setpoints_m = (0.0, 0.0)
        self._active: frozenset = frozenset()

    def on_tick(self, setpoints_m, potentiometer_m) -> ActuatorOutput:
        """One drive-loop period on the latest setpoints and potentiometer readings.

        A NaN or out-of-stroke setpoint is held or clamped by the drive box and reported;
        the commands are always finite.
        """
        if setpoints_m is not None:
            self.setpoints_m = (float(setpoints_m[0]), float(setpoints_m[1]))
        outs = []
        seen = set()
        for i, side in enumerate(SIDES):
            self.drives[i], d = drive_step(self.drives[i], self.setpoints_m[i],
                                           float(potentiometer_m[i]), self.params, self.tick_s)
            outs.append(d)
            if d.setpoint_clamped:
                seen.add(f'{side}_setpoint_clamped')
            for name in (d.fault.split(',') if d.fault else ()):
                seen.add(f'{side}_{name}')
        events = tuple(sorted(seen - self._active))
        self._active = frozenset(seen)
        return ActuatorOutput(np.array([d.command for d in outs]),
                              np.array([d.setpoint_m for d in outs]),
                              np.array([d.error_m for d in outs]), events)
