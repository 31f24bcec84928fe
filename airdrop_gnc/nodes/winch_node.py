"""winch: both steering winches (motor, capstan, backlash, potentiometer) under load.

Takes ``/actuator/motor_command`` and the canopy dynamic pressure
``/sim/truth/dynamic_pressure`` (the load simulator computes each line's tension from
it); publishes ``/winch/state`` (what the hardware measures: potentiometer position,
velocity, tension) and ``/sim/truth/lines`` (the true line pulls the canopy feels) every
tick.  End stops and stalls are reported on ``/diagnostics``.  Parameters:
``steering.*``, ``canopy_area_m2``, ``seed``, ``tick_s``.
"""

from __future__ import annotations

import numpy as np

from airdrop_gnc.nodes.base import GraphNode, run_node
from airdrop_gnc.nodes.parameters import declare_dataclass_parameters, read_dataclass_parameters
from airdrop_sim.drop.run import steering_rng
from airdrop_sim.drop.stages.winch import WinchStage
from airdrop_sim.hardware.steering import SteeringParams
from msg_adapters import graph_messages as gm
from msg_adapters import messages as mm

MOTOR, QBAR = '/actuator/motor_command', '/sim/truth/dynamic_pressure'


class WinchNode(GraphNode):
    def __init__(self, **node_kwargs):
        super().__init__('winch', inputs=(MOTOR, QBAR), **node_kwargs)
        declare_dataclass_parameters(self, SteeringParams, prefix='steering.')
        self.declare_parameter('canopy_area_m2', 90.75)
        self.declare_parameter('seed', 0)
        self.declare_parameter('tick_s', 0.01)
        params = read_dataclass_parameters(self, SteeringParams, 'steering.')
        area = float(self.get_parameter('canopy_area_m2').value)
        tick = float(self.get_parameter('tick_s').value)
        if not area > 0.0:
            raise ValueError(f'canopy_area_m2 must be > 0, got {area}')
        if not 0.0 < tick <= 1.0:
            raise ValueError(f'tick_s must be in (0, 1] s, got {tick}')
        self.stage = WinchStage(params, area, tick,
                                steering_rng(int(self.get_parameter('seed').value)))
        self.commands = np.zeros(2)
        self.q_bar_pa = 0.0
        self._publish(0.0, self.stage.initial_output())
        self.set_status('ok', 'lines at zero')

    def _publish(self, t_s, out) -> None:
        self.publish('/winch/state', mm.winch_state_msg(self.types, t_s, out.potentiometer_m,
                                                        out.velocities_mps, out.tensions_n))
        self.publish('/sim/truth/lines', mm.winch_state_msg(self.types, t_s, out.positions_m,
                                                            out.velocities_mps,
                                                            out.tensions_n))

    def step(self, tick, batch) -> None:
        for msg in batch[MOTOR]:
            try:
                self.commands = gm.motor_command_from_msg(msg)[1]
            except ValueError as err:
                self.report('warn', f'refused a motor command: {err}')
        for msg in batch[QBAR]:
            q = mm.baro_from_msg(msg).pressure_pa
            if np.isfinite(q) and q >= 0.0:
                self.q_bar_pa = q
            else:
                self.report('warn', f'refused dynamic pressure {q!r}: previous load kept')
        out = self.stage.on_tick(self.commands, self.q_bar_pa)
        self._publish(tick.t_s, out)
        for e in out.events:
            if not e.endswith('zero_stop'):      # a slack line resting on its stop is normal
                self.report('warn', f'winch: {e}', condition=e)
        if tick.step % 100 == 0:
            self.set_status('warn' if out.at_stroke_limit.any() else 'ok', 'running',
                            left_m=f'{out.positions_m[0]:.3f}', right_m=f'{out.positions_m[1]:.3f}')


def main(args=None) -> int:
    return run_node(WinchNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
