"""The topic table: valid, importable types, known QoS keys, unique names, the fixed
names of the issue with their types, and the README's table generated from it."""

import importlib
import re
from pathlib import Path

import pytest

from airdrop_gnc.graph import topics as tp
from msg_adapters import graph_messages as gm

README = Path(__file__).resolve().parents[3] / 'README.md'
TABLE_HEADER = '| topic | type | publisher |'

FIXED = {
    '/clock': 'rosgraph_msgs/msg/Clock',
    '/sim/truth/odom': 'nav_msgs/msg/Odometry',
    '/sensors/imu': 'sensor_msgs/msg/Imu',
    '/sensors/gnss/fix': 'sensor_msgs/msg/NavSatFix',
    '/sensors/gnss/vel': 'geometry_msgs/msg/TwistWithCovarianceStamped',
    '/sensors/baro': 'sensor_msgs/msg/FluidPressure',
    '/nav/odom': 'nav_msgs/msg/Odometry',
    '/nav/wind': 'geometry_msgs/msg/Vector3Stamped',
    '/winch/state': 'sensor_msgs/msg/JointState',
    '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
}


@pytest.mark.parametrize('topic', tp.TOPICS, ids=lambda t: t.name)
def test_type_is_a_valid_importable_ros_message(topic):
    assert re.fullmatch(r'[a-z][a-z0-9_]*/msg/[A-Z][A-Za-z0-9]*', topic.type), topic.type
    pkg, _, name = topic.type.split('/')
    module = importlib.import_module(f'{pkg}.msg')
    cls = getattr(module, name)
    assert cls.__name__ == name
    assert topic.short_type == f'{pkg}/{name}'


@pytest.mark.parametrize('topic', tp.TOPICS, ids=lambda t: t.name)
def test_topic_fields_are_well_formed(topic):
    assert topic.qos in tp.QOS_DEPTH
    assert re.fullmatch(r'(/[a-z][a-z0-9_]*)+', topic.name), topic.name
    for field in (topic.publisher, topic.rate, topic.frame, topic.what):
        assert isinstance(field, str) and field.strip()
        assert '|' not in field and '\n' not in field    # would break the markdown table


def test_qos_depths():
    assert tp.QOS_DEPTH == {'lockstep': 200, 'latched': 1, 'clock': 10}


def test_names_are_unique_and_by_name_indexes_all():
    names = [t.name for t in tp.TOPICS]
    assert len(names) == len(set(names))
    assert list(tp.BY_NAME) == names
    assert all(tp.BY_NAME[t.name] is t for t in tp.TOPICS)


@pytest.mark.parametrize('name,type_', sorted(FIXED.items()))
def test_fixed_topics_exist_with_their_types(name, type_):
    assert tp.BY_NAME[name].type == type_


def test_named_constants():
    assert (tp.CLOCK, tp.DIAGNOSTICS, tp.LOCKSTEP_TICK, tp.LOCKSTEP_ACK) == (
        '/clock', '/diagnostics', '/lockstep/tick', '/lockstep/ack')
    assert tp.BY_NAME[tp.CLOCK].qos == 'clock'
    for name in tp.HANDSHAKE:
        assert tp.BY_NAME[name].type == 'diagnostic_msgs/msg/DiagnosticArray'
    assert tp.BY_NAME[tp.LOCKSTEP_TICK].publisher == 'dynamics'


def test_topics_published_by():
    dyn = tp.topics_published_by('dynamics')
    assert all(t.publisher == 'dynamics' for t in dyn)
    assert {'/clock', '/sim/truth/odom', '/sensors/imu', tp.LOCKSTEP_TICK} <= {t.name for t in dyn}
    assert [t.name for t in tp.topics_published_by('navigation')] == [
        '/nav/odom', '/nav/wind', '/nav/air_data']
    assert tp.topics_published_by('nobody') == ()
    by_publisher = sum(len(tp.topics_published_by(p)) for p in {t.publisher for t in tp.TOPICS})
    assert by_publisher == len(tp.TOPICS)


@pytest.mark.parametrize('name,names', [('/guidance/command', gm.GUIDANCE_NAMES),
                                        ('/master/mission', gm.MISSION_NAMES),
                                        ('/nav/air_data', gm.AIR_DATA_NAMES)])
def test_named_value_records_are_described_with_their_wire_names(name, names):
    """The table states the JointState names of each record, in wire order."""
    what = tp.BY_NAME[name].what
    found = [re.search(rf'\b{n}\b', what) for n in names]
    assert all(found), [n for n, f in zip(names, found) if not f]
    assert [f.start() for f in found] == sorted(f.start() for f in found), what


def test_readme_table_generator_shape():
    rows = tp.README_TOPIC_TABLE().split('\n')
    assert rows[0] == '| topic | type | publisher | rate | frame | QoS | what |'
    assert rows[1] == '|---|---|---|---|---|---|---|'
    assert len(rows) == 2 + len(tp.TOPICS)
    for row, t in zip(rows[2:], tp.TOPICS):
        cells = [c.strip() for c in row.strip('|').split('|')]
        assert cells == [f'`{t.name}`', t.short_type, t.publisher, t.rate, t.frame, t.qos,
                         t.what]


def _readme_table(text):
    lines = text.splitlines()
    starts = [i for i, line in enumerate(lines) if line.startswith(TABLE_HEADER)]
    assert len(starts) == 1, (f'README.md must contain exactly one topic table starting '
                              f'{TABLE_HEADER!r}; found {len(starts)}')
    out = []
    for line in lines[starts[0]:]:
        if not line.startswith('|'):
            break
        out.append(line.rstrip())
    return '\n'.join(out)


def test_readme_topic_table_matches_topics():
    assert _readme_table(README.read_text(encoding='utf-8')) == tp.README_TOPIC_TABLE()
