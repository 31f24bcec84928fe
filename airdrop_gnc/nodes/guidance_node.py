"""guidance: homing, energy management, final approach, flare and the landing decision.

Runs on the master controller's control grid (``control_rate_hz``, 4 Hz) on the latest
navigation and wind estimates and the mission the master holds.  Publishes
``/guidance/command``, ``/guidance/phase`` on change, and each phase change (time,
phase, reason) on ``/diagnostics``.  Parameters: ``mission.*``, ``guidance.*``,
``control_rate_hz``.
"""

from __future__ import annotations

from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.guidance.params import GuidanceParams
from airdrop_gnc.nodes.base import GraphNode, run_node
from airdrop_gnc.nodes.parameters import declare_dataclass_parameters, read_dataclass_parameters
from airdrop_sim.drop.stages.guidance import GuidanceStage
from msg_adapters import graph_messages as gm

NAV, WIND, AIR, MISSION = '/nav/odom', '/nav/wind', '/nav/air_data', '/master/mission'


class GuidanceNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('guidance', inputs=(NAV, WIND, AIR, MISSION), **node_kwargs)
        declare_dataclass_parameters(self, Mission, prefix='mission.')
        declare_dataclass_parameters(self, GuidanceParams, prefix='guidance.')
        self.declare_parameter('control_rate_hz', 4.0)
        self.mission = read_dataclass_parameters(self, Mission, 'mission.')
        params = read_dataclass_parameters(self, GuidanceParams, 'guidance.')
        rate = float(self.get_parameter('control_rate_hz').value)
        if not 0.0 < rate <= 100.0:
            raise ValueError(f'control_rate_hz must be in (0, 100], got {rate}')
        self.stage = GuidanceStage(self.mission, params, rate)
        self.nav = self.wind = None
        self._wind_vector = None
        self.set_status('ok', 'waiting for navigation')

    def step(self, tick, batch) -> None:
        for msg in batch[NAV]:
            try:
                self.nav = gm.nav_estimate_from_odometry(msg)
            except ValueError as err:
                self.report('warn', f'refused a navigation estimate: {err}')
        for w, a in zip(batch[WIND], batch[AIR]):
            try:
                self.wind = gm.wind_estimate_from_msgs(w, a)
            except ValueError as err:
                self.report('warn', f'refused a wind estimate: {err}')
        for msg in batch[MISSION]:
            try:
                self.mission = gm.mission_from_msg(msg, self.mission)
            except ValueError as err:
                self.report('warn', f'refused a mission: {err}; previous mission kept')
        cmd, changes = self.stage.on_tick(tick.t_s, self.nav, self.wind, self.mission)
        if cmd is not None:
            self.publish('/guidance/command', gm.guidance_command_msg(self.types, cmd))
        for ch in changes:
            self.publish('/guidance/phase', gm.string_msg(self.types, ch.phase))
            self.report('ok', f'phase {ch.phase} at {ch.t_s:.2f} s: {ch.reason}',
                        phase=ch.phase, phase_start_s=repr(ch.t_s), reason=ch.reason)
        if cmd is not None:
            self.set_status('ok' if self.nav is not None else 'warn', self.stage.status or cmd.phase,
                            phase=cmd.phase)


def main(args=None) -> int:
    return run_node(GuidanceNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
