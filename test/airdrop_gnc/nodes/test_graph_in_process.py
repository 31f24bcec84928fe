"""All nodes in one executor under a private rclpy context and domain id.

One executor serialises every callback of seven nodes on one core (about 2.3 times
real time here).  One test flies the first seconds of the short_hop drop and checks the
state against the one-process loop at the same tick; the other flies a whole
steady_wind drop (about two minutes) and checks it lands within the GNC accuracy and
where airdrop-sim lands.
"""

import math
import os

import numpy as np
import pytest

from airdrop_gnc.graph.config import node_parameters
from airdrop_gnc.nodes.in_process import run_in_process
from airdrop_sim.drop.run import default_tick_s, drop_setup, run_drop
from airdrop_sim.drop.loop import OneProcessLoop
from airdrop_sim.model import state as st
from airdrop_sim.model.presets import load_params
from airdrop_sim.scenario import load_scenario

UNTIL_S = 2.0


def _drop(scenario_name: str):
    """Snowflake, seed 0, lockstep: the model, the scenario, its GNC set-up and the
    parameters of every node."""
    params, scenario = load_params('snowflake'), load_scenario(scenario_name)
    cfg = drop_setup(params, scenario)
    return params, scenario, cfg, node_parameters(
        preset='snowflake', scenario_ref=scenario_name, params=params, scenario=scenario,
        config=cfg, seed=0, lockstep=True)


def _domain(offset: int) -> int:
    return (int(os.environ.get('ROS_DOMAIN_ID', '9')) + offset) % 200 + 1


def _loop_state(params, scenario, cfg, until_s):
    """The one-process loop stopped at ``until_s``."""
    loop = OneProcessLoop(params, scenario, 0, cfg, default_tick_s(params.integration.step_s))
    while loop.tick().frame.t_s < until_s - 1e-9:
        pass
    return loop.frame.t_s, loop.dynamics.x.copy()


def test_all_nodes_in_one_executor_fly_the_one_process_loop():
    params, scenario, cfg, parameters = _drop('short_hop')
    out = run_in_process(parameters, _domain(101), until_s=UNTIL_S, timeout_s=300)
    t, x = _loop_state(params, scenario, cfg, out['t_s'])
    assert t == out['t_s']
    # Not bit-identical: the wire rounds stamps to the nanosecond, and the navigation
    # filter compares sample times (GNSS replay, checkpoints), so a few comparisons fall
    # the other way; the multi-process test shows the landing agrees within a centimetre
    dx = out['state'] - x
    assert np.max(np.abs(dx[st.JOINT_POSITION_NED])) < 0.005, dx
    assert np.max(np.abs(dx[st.JOINT_VELOCITY_NED])) < 0.01, dx


@pytest.mark.slow
def test_a_whole_drop_in_one_executor_lands_within_15_m_into_the_wind():
    params, scenario, _, parameters = _drop('steady_wind')
    out = run_in_process(parameters, _domain(113), timeout_s=1200)
    status = out['status']
    landing = np.array([float(status['landing_east_m']), float(status['landing_north_m'])])
    assert float(status['miss_m']) < 15.0, status
    assert float(status['final_heading_to_wind_deg']) < 20.0, status
    sim = run_drop(params, scenario, 0).summary
    assert math.hypot(*(landing - sim['landing_enu_m'])) < 1.0, (status, sim)
    assert out['touchdown_s'] == pytest.approx(sim['flight_time_s'], abs=0.05)
