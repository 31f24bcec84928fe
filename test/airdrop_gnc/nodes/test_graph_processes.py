"""The node graph as separate processes over DDS: the same executables ros2 run starts.

Each test has its own ROS_DOMAIN_ID and keeps discovery on localhost.  The equivalence
and determinism runs fly a one-minute drop (short_hop, too close to the target for
accurate guidance).  The observed run flies a whole steady_wind drop (about three and a
half minutes of wall time), where a new target is sent mid-flight and the drop must
land within the GNC accuracy of it.
"""

from __future__ import annotations

import json
import os
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).parent
SCENARIO = 'short_hop'
OBSERVED_SCENARIO = 'steady_wind'
PRESET = 'snowflake'

pytestmark = pytest.mark.slow


def _domain(k: int) -> int:
    return (int(os.environ.get('ROS_DOMAIN_ID', '7')) + 17 * k) % 200 + 1


@pytest.fixture(scope='module')
def sim_summary():
    from airdrop_sim.drop.run import run_drop
    from airdrop_sim.model.presets import load_params
    from airdrop_sim.scenario import load_scenario
    return run_drop(load_params(PRESET), load_scenario(SCENARIO), 0).summary


@pytest.fixture(scope='module')
def graph_runs(plain_drop, recorded_drop):
    """Two lockstep runs of the same drop, the second with two recorders taking part
    (see conftest.py)."""
    return [plain_drop, recorded_drop[0]]


def test_lockstep_graph_repeats_to_the_centimetre(graph_runs):
    a, b = graph_runs
    assert np.hypot(*np.subtract(a['landing_enu_m'], b['landing_enu_m'])) < 0.01, (a, b)
    assert a['flight_time_s'] == pytest.approx(b['flight_time_s'], abs=1e-9)
    assert a['phases'] == b['phases']
    assert a['mode'] == 'lockstep' and a['sim_s_per_wall_s'] > 0.0


def test_lockstep_graph_lands_where_airdrop_sim_does(graph_runs, sim_summary):
    g = graph_runs[0]
    gap = np.hypot(*np.subtract(g['landing_enu_m'], sim_summary['landing_enu_m']))
    assert gap < 1.0, (g, sim_summary)
    assert [p['name'] for p in g['phases']] == [p['name'] for p in sim_summary['phases']]
    assert g['flight_time_s'] == pytest.approx(sim_summary['flight_time_s'], abs=0.05)
    keys = set(sim_summary) | {'sim_s_per_wall_s', 'mode'}
    assert keys <= set(g)


# ---------------------------------------------------------------------- one observed run

class _Probe:
    """Subscribes to every topic of the table and keeps what a test needs."""

    def __init__(self, domain_id):
        import rclpy
        from rclpy.node import Node

        from airdrop_gnc.graph import topics as tp
        from airdrop_gnc.nodes.base import message_class, qos_for
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = Node('probe', context=self.context)
        self.msgs: dict[str, list] = {t.name: [] for t in tp.TOPICS}
        self.types = {}
        for t in tp.TOPICS:
            self.node.create_subscription(message_class(t.type), t.name,
                                          lambda m, n=t.name: self._on(n, m), qos_for(t))
        from rclpy.executors import SingleThreadedExecutor
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def _on(self, name, msg):
        self.msgs[name].append(msg)

    def spin(self, seconds):
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)

    def close(self):
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def _t(msg) -> float:
    return msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec


@pytest.fixture(scope='module')
def observed(tmp_path_factory):
    """A lockstep steady_wind drop watched by a probe; a new target 141 m from the first
    is sent at 20 s (homing) from the ground station's command line; after touchdown
    the winch is killed."""
    from airdrop_gnc.graph.config import NODES, node_parameters, write_params_files
    from airdrop_gnc.graph.processes import NodeProcess, graph_environment, stop_all
    from airdrop_sim.drop.run import drop_setup
    from airdrop_sim.model.presets import load_params
    from airdrop_sim.scenario import load_scenario
    from msg_adapters import graph_messages as gm

    run_dir = tmp_path_factory.mktemp('observed')
    domain = _domain(3)
    params, scenario = load_params(PRESET), load_scenario(OBSERVED_SCENARIO)
    parameters = node_parameters(preset=PRESET, scenario_ref=OBSERVED_SCENARIO, params=params,
                                 scenario=scenario, config=drop_setup(params, scenario),
                                 seed=0, lockstep=True)
    files = write_params_files(parameters, run_dir)
    env = graph_environment(domain)
    probe = _Probe(domain)
    procs = [NodeProcess(n, files[n], env, run_dir / f'{n}.log') for n in NODES]
    out = {'new_target_enu_m': [100.0, -100.0]}
    try:
        sent = False
        end = time.monotonic() + 1200
        touchdown = None
        while touchdown is None:
            probe.spin(0.2)
            assert all(p.alive() for p in procs), [p.tail() for p in procs if not p.alive()]
            assert time.monotonic() < end, 'no touchdown'
            clock = probe.msgs['/clock']
            t_sim = gm.clock_from_msg(clock[-1]) if clock else 0.0
            if not sent and t_sim > 20.0:
                req = json.dumps({'kind': 'new_target', 'target_enu_m': out['new_target_enu_m']})
                res = subprocess.run(_ground_send_command(req), env=env,
                                     capture_output=True, text=True, timeout=60)
                assert res.returncode == 0, res.stderr
                out['sent_at_s'] = t_sim
                sent = True
            for arr in probe.msgs['/diagnostics']:
                for s in arr.status:
                    if s.name == 'dynamics' and s.message == 'touchdown':
                        touchdown = {kv.key: kv.value for kv in s.values}
        out['touchdown'] = touchdown
        probe.spin(1.0)
        winch = next(p for p in procs if p.name == 'winch')
        out['diagnostics_at_kill'] = len(probe.msgs['/diagnostics'])
        winch.proc.kill()
        probe.spin(8.0)
        out['msgs'] = probe.msgs
        yield out
    finally:
        stop_all(procs)
        probe.close()


def _ground_send_command(request: str) -> list:
    from airdrop_gnc.graph.processes import executable
    return executable('ground_station') + ['--send', request]


RATES_HZ = {'/sensors/imu': 100.0, '/sensors/gnss/fix': 5.0, '/sensors/gnss/vel': 5.0,
            '/sensors/baro': 25.0, '/sensors/mag': 50.0, '/sim/truth/odom': 100.0,
            '/nav/odom': 100.0, '/guidance/command': 4.0, '/master/line_setpoint': 4.0,
            '/winch/state': 100.0, '/actuator/motor_command': 100.0}
FRAMES = {'/sensors/imu': 'imu_link', '/sensors/gnss/fix': 'gnss', '/sensors/gnss/vel': 'map',
          '/sensors/baro': 'baro', '/sensors/mag': 'imu_link', '/sim/truth/odom': 'map',
          '/nav/odom': 'map', '/nav/wind': 'map', '/sim/truth/wind': 'map'}


def test_every_topic_of_the_table_is_published_with_its_type(observed):
    from airdrop_gnc.graph import topics as tp
    from msg_adapters.messages import message_type_name
    for t in tp.TOPICS:
        if t.name in ('/ground/operator',):
            continue                   # the operator's, received by the ground station
        msgs = observed['msgs'][t.name]
        assert msgs, f'{t.name}: nothing published'
        assert message_type_name(msgs[0]) == t.type, t.name


def test_rates_and_frames(observed):
    flight = float(observed['touchdown']['touchdown_s'])
    # /clock has the ROS default QoS (volatile, keep-last 10): a slow subscriber like
    # this probe may miss some, so only its order and end are checked
    clock = np.array([m.clock.sec + 1e-9 * m.clock.nanosec for m in observed['msgs']['/clock']])
    assert np.all(np.diff(clock) > 0.0) and clock[-1] == pytest.approx(flight, abs=1e-6)
    # the publishers' rate from the stamp spacing: under load this probe, not a lockstep
    # participant, may lose samples a reliable keep-last writer has already dropped (on
    # CI, with both cores busy, it once kept 49 % of the IMU's), so the period is the
    # shortest common spacing (10th percentile: a publisher at half rate still shows
    # twice it) and a quarter of the messages must have arrived
    for name, hz in RATES_HZ.items():
        stamps = np.array([_t(m) for m in observed['msgs'][name]])
        inside = stamps[(stamps > 5.0) & (stamps < flight - 1.0)]
        assert len(inside) > 0.25 * hz * (flight - 6.0), f'{name}: most messages missing'
        assert 1.0 / np.percentile(np.diff(inside), 10) == pytest.approx(hz, rel=0.01), name
        assert np.all(np.diff(stamps) >= -1e-9), f'{name}: stamps go back'
    for name, frame in FRAMES.items():
        assert {m.header.frame_id for m in observed['msgs'][name]} == {frame}, name
    odom = observed['msgs']['/sim/truth/odom'][-1]
    assert odom.child_frame_id == 'base_link'


def test_a_ground_station_command_changes_the_target_and_the_drop_goes_there(observed):
    from msg_adapters import graph_messages as gm
    uplink = observed['msgs']['/ground/uplink']
    assert len(uplink) == 1
    cmd = gm.ground_command_from_json(uplink[0].data)
    assert cmd.kind == 'new_target'
    east, north = observed['new_target_enu_m']
    assert cmd.target_ne_m == (north, east)
    missions = observed['msgs']['/master/mission']
    _, last = gm.named_values_from_msg(missions[-1], gm.MISSION_NAMES)
    assert (last['target_east'], last['target_north']) == (east, north)
    td = observed['touchdown']
    landing = np.array([float(td['landing_east_m']), float(td['landing_north_m'])])
    assert np.hypot(*(landing - [east, north])) < 15.0, (landing, td)
    phases = [s for arr in observed['msgs']['/diagnostics'] for s in arr.status
              if s.name == 'guidance' and 'new mission' in s.message]
    assert phases, 'guidance did not re-plan for the new mission'


def test_a_killed_node_shows_as_stale(observed):
    from msg_adapters import graph_messages as gm
    after_kill = observed['msgs']['/diagnostics'][observed['diagnostics_at_kill']:]
    stale = {s.name for arr in after_kill for s in arr.status
             if gm.diagnostic_level(s) == 'stale'}
    assert stale == {'winch'}, stale


def test_a_bad_parameter_is_named_and_exits_non_zero(tmp_path):
    from airdrop_gnc.graph.processes import executable, graph_environment
    bad = tmp_path / 'bad.yaml'
    bad.write_text('actuator:\n  ros__parameters:\n    drive:\n      kp_per_m: .nan\n'
                   '    tick_s: 0.01\n')
    names = subprocess.run(executable('actuator') + ['--help'], capture_output=True, text=True,
                           timeout=60)
    assert names.returncode == 0
    res = subprocess.run(executable('actuator') + ['--ros-args', '--params-file', str(bad)],
                         env=graph_environment(_domain(4)), capture_output=True, text=True,
                         timeout=60)
    assert res.returncode == 2, (res.stdout, res.stderr)
    assert 'drive.' in res.stderr and 'bad parameter' in res.stderr

