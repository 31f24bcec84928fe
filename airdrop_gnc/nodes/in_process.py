"""Every node of the graph in one process and one executor, under a private context.

For tests and debugging: the same node classes ``ros2 run`` starts, wired over DDS on a
private domain, spun by one executor until touchdown.
"""

from __future__ import annotations

import time

import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.parameter import Parameter

from airdrop_gnc.graph.config import flat_parameters
from airdrop_gnc.nodes.actuator_node import ActuatorNode
from airdrop_gnc.nodes.dynamics_node import DynamicsNode
from airdrop_gnc.nodes.ground_station_node import GroundStationNode
from airdrop_gnc.nodes.guidance_node import GuidanceNode
from airdrop_gnc.nodes.master_controller_node import MasterControllerNode
from airdrop_gnc.nodes.navigation_node import NavigationNode
from airdrop_gnc.nodes.winch_node import WinchNode

__all__ = ['NODE_CLASSES', 'run_in_process']

NODE_CLASSES = {
    'dynamics': DynamicsNode, 'navigation': NavigationNode, 'guidance': GuidanceNode,
    'master_controller': MasterControllerNode, 'actuator': ActuatorNode, 'winch': WinchNode,
    'ground_station': GroundStationNode,
}


def _overrides(values: dict) -> list:
    return [Parameter(k, value=v) for k, v in flat_parameters(values).items()]


def run_in_process(parameters: dict, domain_id: int, *, timeout_s: float = 600.0,
                   until_s: float | None = None, extra_nodes=()) -> dict:
    """Spin all nodes until touchdown (or simulated time ``until_s``); returns the
    dynamics' state then: ``touchdown_s``, ``t_s``, ``state`` (the 9-DoF state vector),
    ``status`` (its diagnostic values).

    ``parameters`` is ``graph.config.node_parameters(...)``.  Raises TimeoutError with
    the last simulated time when the drop does not end within ``timeout_s`` wall time.
    """
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    nodes = []
    try:
        for name, cls in NODE_CLASSES.items():
            nodes.append(cls(context=context, parameter_overrides=_overrides(parameters[name])))
        executor = EventsExecutor(context=context)
        for n in list(nodes) + list(extra_nodes):
            executor.add_node(n)
        dynamics = nodes[0]
        end = time.monotonic() + timeout_s
        while not dynamics.stage.landed and (until_s is None or dynamics.stage.t_s < until_s):
            executor.spin_once(timeout_sec=0.1)
            if time.monotonic() > end:
                raise TimeoutError(f'no touchdown after {timeout_s} s wall '
                                   f'(sim time {dynamics.stage.t_s:.2f} s)')
        for _ in range(50):                  # let the last messages land
            executor.spin_once(timeout_sec=0.0)
        return {'touchdown_s': dynamics.stage.touchdown_s, 't_s': dynamics.stage.t_s,
                'state': dynamics.stage.x.copy(), 'status': dict(dynamics._status[2])}
    finally:
        for n in nodes:
            n.on_shutdown()
            n.destroy_node()
        rclpy.try_shutdown(context=context)
