"""airdrop-graph --bag: the recorder node in a lockstep drop, and the analysis of its bag."""

from __future__ import annotations

import os

import numpy as np
import pytest

from airdrop_gnc.graph import topics as tp

pytestmark = pytest.mark.slow

# one message a tick (the winch also publishes its state once before the first tick)
PER_TICK = {'/sim/truth/odom': 0, '/sim/truth/wind': 0, '/sim/truth/dynamic_pressure': 0,
            '/actuator/motor_command': 0, '/sim/truth/lines': 1, '/winch/state': 1}


def _domain() -> int:
    return (int(os.environ.get('ROS_DOMAIN_ID', '5')) + 131) % 200 + 1


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    from airdrop_gnc.nodes.graph_runner import run_graph
    bag = tmp_path_factory.mktemp('bag') / 'drop'
    summary = run_graph(preset='snowflake', scenario_ref='short_hop', seed=0, mode='lockstep',
                        bag=str(bag), run_dir=tmp_path_factory.mktemp('run'), timeout_s=600,
                        domain_id=_domain())
    return summary, bag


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
