"""actuator: the two motor drive boxes, a position loop on the winch potentiometers.

Takes ``/master/line_setpoint`` (held between updates) and ``/winch/state`` (position =
potentiometer reading), publishes ``/actuator/motor_command`` every tick.  A NaN or
out-of-stroke set-point is held or clamped and reported.  Parameters: ``drive.*``,
``tick_s``.
"""

from __future__ import annotations

import numpy as np

from airdrop_gnc.nodes.base import GraphNode, run_node
from airdrop_gnc.nodes.parameters import declare_dataclass_parameters, read_dataclass_parameters
from airdrop_sim.drop.stages.actuator import ActuatorStage
from airdrop_sim.hardware.drive_box import DriveBoxParams
from msg_adapters import graph_messages as gm
from msg_adapters import messages as mm

SETPOINT, WINCH = '/master/line_setpoint', '/winch/state'


class ActuatorNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('actuator', inputs=(SETPOINT, WINCH), **node_kwargs)
        declare_dataclass_parameters(self, DriveBoxParams, prefix='drive.')
        self.declare_parameter('tick_s', 0.01)
        params = read_dataclass_parameters(self, DriveBoxParams, 'drive.')
        tick = float(self.get_parameter('tick_s').value)
        if not 0.0 < tick <= 1.0:
            raise ValueError(f'tick_s must be in (0, 1] s, got {tick}')
        self.stage = ActuatorStage(params, tick)
        self.potentiometer_m = np.zeros(2)
        self.set_status('ok', 'holding zero')

    def step(self, tick, batch) -> None:
        setpoint = None
        for msg in batch[SETPOINT]:
            try:
                setpoint = gm.line_setpoint_from_msg(msg)[1]
            except ValueError as err:
                self.report('warn', f'refused a set-point message: {err}')
        for msg in batch[WINCH]:
            try:
                self.potentiometer_m = mm.winch_state_from_msg(msg).position_m
            except ValueError as err:
                self.report('warn', f'refused a winch state: {err}')
        out = self.stage.on_tick(setpoint, self.potentiometer_m)
        self.publish('/actuator/motor_command', gm.motor_command_msg(self.types, tick.t_s,
                                                                      out.commands))
        for e in out.events:
            self.report('warn', f'drive box: {e}', condition=e)


def main(args=None) -> int:
    return run_node(ActuatorNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
