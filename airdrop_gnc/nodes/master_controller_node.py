"""master_controller: the emulated flight computer (seed 002 section 4.3).

Holds the mission, arbitrates between guidance and valid ground commands (an invalid,
stale or malformed one is refused and reported on ``/diagnostics``), and outputs the
line-pull set-points at ``master.control_rate_hz``.  Publishes ``/master/line_setpoint``,
``/master/mission`` and ``/master/cluster_release`` on change.  Parameters:
``mission.*``, ``master.*``, ``tick_s``.
"""

from __future__ import annotations

from airdrop_gnc.control.master_controller import MasterParams
from airdrop_gnc.guidance.mission import Mission
from airdrop_gnc.nodes.base import GraphNode, run_node
from airdrop_gnc.nodes.parameters import declare_dataclass_parameters, read_dataclass_parameters
from airdrop_sim.drop.stages.master import MasterStage
from msg_adapters import graph_messages as gm

GUIDANCE, NAV, UPLINK = '/guidance/command', '/nav/odom', '/ground/uplink'


class MasterControllerNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('master_controller', inputs=(GUIDANCE, NAV, UPLINK), **node_kwargs)
        declare_dataclass_parameters(self, Mission, prefix='mission.')
        declare_dataclass_parameters(self, MasterParams, prefix='master.')
        self.declare_parameter('tick_s', 0.01)
        mission = read_dataclass_parameters(self, Mission, 'mission.')
        params = read_dataclass_parameters(self, MasterParams, 'master.')
        tick = float(self.get_parameter('tick_s').value)
        if not 0.0 < tick <= 1.0:
            raise ValueError(f'tick_s must be in (0, 1] s, got {tick}')
        self.stage = MasterStage(mission, params, tick)
        self.guidance = self.nav = None
        self.published_mission = self.stage.mission
        self.release = False
        self.publish('/master/mission', gm.mission_msg(self.types, 0.0, self.stage.mission))
        self.publish('/master/cluster_release', gm.bool_msg(self.types, False))
        self.set_status('ok', 'mission loaded')

    def step(self, tick, batch) -> None:
        for msg in batch[GUIDANCE]:
            try:
                self.guidance = gm.guidance_command_from_msg(msg)
            except ValueError as err:
                self.report('warn', f'refused a guidance command: {err}')
        for msg in batch[NAV]:
            try:
                self.nav = gm.nav_estimate_from_odometry(msg)
            except ValueError as err:
                self.report('warn', f'refused a navigation estimate: {err}')
        ground = []
        for msg in batch[UPLINK]:
            try:
                ground.append(gm.ground_command_from_json(msg.data))
            except ValueError as err:
                self.report('warn', f'refused ground command: malformed: {err}')
        out = self.stage.on_tick(tick.t_s, self.guidance, self.nav, tuple(ground))
        for event in out.events:
            self.report('warn' if 'refused' in event or 'hold' in event else 'ok', event)
        if out.line_pull is not None:
            self.publish('/master/line_setpoint', gm.line_setpoint_msg(
                self.types, tick.t_s, (out.line_pull.left_m, out.line_pull.right_m)))
        if out.mission != self.published_mission:
            self.published_mission = out.mission
            self.publish('/master/mission', gm.mission_msg(self.types, tick.t_s, out.mission))
        if out.release_cluster and not self.release:
            self.release = True
            self.publish('/master/cluster_release', gm.bool_msg(self.types, True))
            self.report('ok', f'landing cluster release requested at {tick.t_s:.2f} s')
        if out.line_pull is not None:
            self.set_status('warn' if out.held else 'ok', f'{out.source}',
                            source=out.source, phase=str(out.phase))


def main(args=None) -> int:
    return run_node(MasterControllerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
