"""Guidance: mission, flight phases, homing, energy management, final approach, flare (no rclpy).

    state = guidance_init(mission, params, t0_s)
    state, command, phase_changes = guidance_step(state, nav, wind, mission, params, t_s)
"""

from airdrop_gnc.guidance.command import PHASES, GuidanceCommand, PhaseChange
from airdrop_gnc.guidance.guidance import GuidanceState, guidance_init, guidance_step
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.guidance.params import GuidanceParams

__all__ = ['PHASES', 'GuidanceCommand', 'GuidanceParams', 'GuidanceState', 'Mission',
           'PhaseChange', 'guidance_init', 'guidance_step']
