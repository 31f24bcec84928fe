"""airdrop-graph --bag: the recorder node in a lockstep drop, the analysis of its bag, a
recorder killed mid-drop, and the replay of the bag into fresh navigation and guidance
nodes."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from airdrop_gnc.graph import topics as tp

pytestmark = pytest.mark.slow

# one message a tick (the winch also publishes its state once before the first tick)
PER_TICK = {'/sim/truth/odom': 0, '/sim/truth/wind': 0, '/sim/truth/dynamic_pressure': 0,
            '/actuator/motor_command': 0, '/sim/truth/lines': 1, '/winch/state': 1}


def _domain() -> int:
    return (int(os.environ.get('ROS_DOMAIN_ID', '5')) + 131) % 200 + 1


PRESET, SCENARIO = 'snowflake', 'short_hop'     # as the conftest's recorded_drop


@pytest.fixture(scope='module')
def recorded(recorded_drop):
    summary, mcap, _ = recorded_drop
    return summary, mcap


def test_the_analysis_of_the_bag_gives_the_graph_summary(recorded):
    from airdrop_gnc.traces.analyze import analyze_bag
    summary, bag = recorded
    analysis = analyze_bag(bag)
    for key in ('miss_m', 'landing_enu_m', 'final_heading_to_wind_deg', 'touchdown_vertical_mps',
                'touchdown_horizontal_mps', 'flight_time_s', 'phases'):
        assert analysis[key] == summary[key], key
    assert analysis['navigation_error'] is not None and analysis['control_effort'] is not None


def test_every_message_of_the_drop_is_in_the_bag(recorded):
    from airdrop_gnc.traces.reader import open_bag
    summary, path = recorded
    bag = open_bag(path)
    assert bag.complete
    expected = {t.name for t in tp.TOPICS} - set(tp.HANDSHAKE)
    assert set(bag.topics) == expected
    for name, (type_name, _count) in bag.topics.items():
        assert type_name == tp.BY_NAME[name].type
        assert bag.qos(name), f'{name}: no offered QoS in the metadata'
    counts = {name: count for name, (_, count) in bag.topics.items()}
    ticks = counts['/clock']
    assert ticks == pytest.approx(summary['flight_time_s'] / 0.01, abs=2)
    for name, extra in PER_TICK.items():
        assert counts[name] == ticks + extra, name
    assert abs(counts['/sensors/imu'] - ticks) <= 1
    assert counts['/sensors/gnss/fix'] == counts['/sensors/gnss/vel']
    assert counts['/guidance/command'] == pytest.approx(summary['flight_time_s'] * 4, abs=2)
    stamps = np.asarray(bag.stamps_ns('/sim/truth/odom')) / 1e9
    assert stamps[0] == 0.0 and stamps[-1] == pytest.approx(summary['flight_time_s'], abs=1e-9)
    assert np.all(np.diff(stamps) > 0.0)


def test_an_existing_bag_path_is_refused(tmp_path):
    from airdrop_gnc.nodes.graph_runner import run_graph
    existing = tmp_path / 'drop'
    existing.mkdir()
    (existing / 'keep.txt').write_text('mine')
    with pytest.raises(ValueError, match='never overwritten'):
        run_graph(preset='snowflake', scenario_ref='short_hop', bag=str(existing))
    assert (existing / 'keep.txt').read_text() == 'mine'


def test_the_sqlite3_and_mcap_bags_of_the_drop_hold_the_same_messages(recorded_drop):
    from collections import Counter

    from airdrop_gnc.traces.compare import canonical_cdr
    from airdrop_gnc.traces.reader import open_bag
    _, mcap_path, sqlite_path = recorded_drop
    with open_bag(mcap_path) as mcap, open_bag(sqlite_path) as sqlite:
        assert sqlite.complete and list(sqlite_path.glob('*.db3'))
        assert not list(sqlite_path.glob('*.mcap'))
        assert {n: t for n, (t, _) in mcap.topics.items()} == \
            {n: t for n, (t, _) in sqlite.topics.items()}
        last_ns = max(mcap.stamps_ns('/clock'))

        def messages(bag):
            # Both recorders get the same wire bytes of another node's message, but a
            # recorder's own /diagnostics reach it serialised apart, with other stale
            # CDR padding: that topic is compared as content (see canonical_cdr)
            out = {}
            for topic, t_ns, raw in bag.raw_messages():
                msg = canonical_cdr(bag, topic, raw) if topic == tp.DIAGNOSTICS else bytes(raw)
                out.setdefault(topic, Counter())[(t_ns, msg)] += 1
            return out
        a, b = messages(mcap), messages(sqlite)
    assert set(a) == set(b)
    for topic in a:
        if topic != tp.DIAGNOSTICS:
            assert a[topic] == b[topic], topic      # the same messages at the same stamps
            continue
        # Every node publishes /diagnostics, and a tick counts the topic, not each
        # publisher: two recorders may take a heartbeat one step apart.  What arrives
        # after the last tick (heartbeats while the graph stops) is written at each
        # recorder's own shutdown.  So: the same messages, whatever their stamp, and
        # each bag holds everything the other took before the last tick.
        every_a, every_b, early_a, early_b = Counter(), Counter(), Counter(), Counter()
        for (t, msg), n in a[topic].items():
            every_a[msg] += n
            early_a[msg] += n if t < last_ns else 0
        for (t, msg), n in b[topic].items():
            every_b[msg] += n
            early_b[msg] += n if t < last_ns else 0
        assert not +(early_a - every_b) and not +(early_b - every_a)
        assert sum(early_a.values()) > 0.9 * sum(every_a.values())
    assert sum(sum(c.values()) for c in a.values()) > 20000


def test_replaying_the_bag_into_fresh_navigation_and_guidance_reproduces_them(
        recorded, tmp_path):
    """The player leads a fresh navigation and guidance through the recorded steps: their
    outputs are the recorded ones bit for bit (stated tolerance: 1 nm, 1e-9 m/s, 1e-9 deg;
    measured: identical bytes)."""
    from airdrop_gnc.graph.config import node_parameters
    from airdrop_gnc.graph.replay import replay_bag
    from airdrop_gnc.traces.compare import compare_estimates
    from airdrop_sim.drop.run import drop_setup
    from airdrop_sim.model.presets import load_params
    from airdrop_sim.scenario import load_scenario
    _, bag = recorded
    params, scenario = load_params(PRESET), load_scenario(SCENARIO)
    parameters = node_parameters(preset=PRESET, scenario_ref=SCENARIO, params=params,
                                 scenario=scenario, config=drop_setup(params, scenario), seed=0,
                                 lockstep=True)
    out = replay_bag(bag, tmp_path / 'replay', node_parameters=parameters,
                     nodes=('navigation', 'guidance'), run_dir=tmp_path / 'run',
                     timeout_s=600, domain_id=_domain() + 1)
    c = compare_estimates(bag, out)
    assert c['replayed_count'] == c['recorded_count'] == c['common_count'] > 5000
    assert c['max_position_diff_m'] <= 1e-9
    assert c['max_velocity_diff_mps'] <= 1e-9
    assert c['max_attitude_diff_deg'] <= 1e-9
    assert c['wind_common_count'] > 100 and c['max_wind_diff_mps'] <= 1e-9
    assert set(c['topics']) == {'/nav/odom', '/nav/wind', '/nav/air_data', '/guidance/command',
                                '/guidance/phase'}
    for topic, n in c['topics'].items():
        assert n['recorded'] == n['replayed'] == n['identical'] > 0, (topic, n)


def test_a_recorder_killed_mid_drop_leaves_all_but_the_last_second(tmp_path):
    import signal

    import rclpy

    from airdrop_gnc.nodes.graph_runner import run_graph
    from airdrop_gnc.traces.reader import open_bag
    kill_at_s = 15.0
    seen = {}

    def kill_recorder(watcher, procs):
        if 'killed_at_s' in seen or watcher.t_s < kill_at_s:
            return
        procs['recorder'].proc.send_signal(signal.SIGKILL)
        procs['recorder'].proc.wait()
        seen['killed_at_s'] = watcher.t_s
        # the graph halts at the step the recorder never acks: watch the clock settle
        last, quiet_since = watcher.t_s, time.monotonic()
        while time.monotonic() - quiet_since < 2.0:
            rclpy.spin_once(watcher, timeout_sec=0.1)
            if watcher.t_s != last:
                last, quiet_since = watcher.t_s, time.monotonic()
        seen['halted_at_s'] = watcher.t_s

    path = tmp_path / 'killed'
    with pytest.raises(RuntimeError, match='recorder exited with -9'):
        run_graph(preset=PRESET, scenario_ref=SCENARIO, seed=0, mode='lockstep', bag=str(path),
                  run_dir=tmp_path / 'run', timeout_s=600, domain_id=_domain() + 2,
                  on_clock=kill_recorder)
    assert seen['halted_at_s'] >= seen['killed_at_s'] >= kill_at_s
    with open_bag(path) as bag:
        assert bag.complete is False
        clock = np.asarray(bag.stamps_ns('/clock')) / 1e9
        odom = np.asarray(bag.stamps_ns('/sim/truth/odom')) / 1e9
        imu_count = bag.topics['/sensors/imu'][1]
    # every tick from release on, none missing, up to within a second of the halt
    assert clock[0] == 0.0 and np.allclose(np.diff(clock), 0.01, atol=1e-6)
    assert clock[-1] >= seen['halted_at_s'] - 1.0 - 0.01, (clock[-1], seen)
    assert np.array_equal(odom, clock)
    assert abs(imu_count - len(clock)) <= 1
