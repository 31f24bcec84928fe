"""What guidance asks of the controller, and the phases it flies through."""

from __future__ import annotations

from dataclasses import dataclass

PHASES = ('homing', 'energy_management', 'final_approach', 'flare', 'landed')


@dataclass(frozen=True)
class GuidanceCommand:
    """A turn-rate demand (positive: clockwise seen from above, NED yaw rate) and a
    symmetric brake demand (fraction of the stroke), with the phase that produced them.

    ``heading_demand_rad`` is the heading the turn rate steers to (clockwise from north)
    when the phase tracks one, else None.  ``release_cluster`` is the landing decision.
    """

    t_s: float
    phase: str
    turn_rate_demand_radps: float
    brake_sym: float
    heading_demand_rad: float | None = None
    release_cluster: bool = False


@dataclass(frozen=True)
class PhaseChange:
    t_s: float
    phase: str
    reason: str
