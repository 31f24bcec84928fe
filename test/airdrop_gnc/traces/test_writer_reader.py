import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from rosbags.interfaces import QosDurability, QosHistory, QosReliability
from rosbags.rosbag2 import Reader
from ruamel.yaml import YAML

from airdrop_gnc.traces.errors import BagCorruptError, BagExistsError, BagNotFoundError
from airdrop_gnc.traces.reader import find_gaps, open_bag, topic_stats
from airdrop_gnc.traces.writer import SegmentedBagWriter, _dump_yaml, topics_from_table
from msg_adapters import graph_messages as gm
from msg_adapters import messages as mm

TOPICS = [('/sim/truth/odom', 'nav_msgs/msg/Odometry', 'lockstep'),
          ('/guidance/phase', 'std_msgs/msg/String', 'latched'),
          ('/clock', 'rosgraph_msgs/msg/Clock', 'clock'),
          ('/sensors/imu', 'sensor_msgs/msg/Imu', 'lockstep')]     # never written


def _write(path, kit, storage, t_end=3.45, dt=0.01, gap=None, segment_s=1.0):
    ts, T = kit.store
    counts = {'/sim/truth/odom': 0, '/guidance/phase': 0, '/clock': 0}
    with SegmentedBagWriter(path, TOPICS, storage=storage, segment_s=segment_s,
                            fsync=False) as w:
        for k in range(int(round(t_end / dt)) + 1):
            t = k * dt
            if gap and gap[0] < t < gap[1]:
                continue
            w.write('/sim/truth/odom', kit.ns(t), kit.cdr(ts, mm.odometry_msg(
                T, t, [1.0, 2.0, -t], [0, 0, 1], [1, 0, 0, 0], [0, 0, 0])))
            counts['/sim/truth/odom'] += 1
            if k % 10 == 0:
                w.write('/clock', kit.ns(t), kit.cdr(ts, gm.clock_msg(T, t)))
                counts['/clock'] += 1
        w.write('/guidance/phase', kit.ns(1.0), kit.cdr(ts, gm.string_msg(T, 'homing')))
        counts['/guidance/phase'] += 1
    return counts


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_round_trip(tmp_path, kit, storage):
    path = tmp_path / 'bag'
    counts = _write(path, kit, storage)
    ext = '.mcap' if storage == 'mcap' else '.db3'
    assert sorted(p.name for p in path.iterdir()) == sorted(
        [f'bag_{i}{ext}' for i in range(4)] + ['metadata.yaml'])      # .partial removed
    with Reader(path) as r:                                           # plain rosbags
        got = {name: info.msgcount for name, info in r.topics.items()}
        assert got == {**counts, '/sensors/imu': 0}
        assert sum(1 for _ in r.messages()) == sum(counts.values())
        by = {c.topic: c for c in r.connections}
        for name, _, key in TOPICS:
            q = by[name].ext.offered_qos_profiles
            assert len(q) == 1 and q[0].history == QosHistory.KEEP_LAST
            assert q[0].reliability == QosReliability.RELIABLE
            assert q[0].depth == {'lockstep': 200, 'latched': 1, 'clock': 10}[key]
            assert q[0].durability == (QosDurability.VOLATILE if key == 'clock'
                                       else QosDurability.TRANSIENT_LOCAL)
            assert by[name].msgdef.data and by[name].digest.startswith('RIHS01_')
    meta = YAML(typ='safe').load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['storage_identifier'] == storage and meta['version'] == 8
    assert [f['message_count'] for f in meta['files']] == [110, 110, 110, 46 + 5 + 1]
    assert meta['duration']['nanoseconds'] == kit.ns(3.45)
    with open_bag(path) as bag:
        assert bag.complete is True
        stamps, values = [], []
        for topic, t_ns, msg in bag.messages('/sim/truth/odom'):
            stamps.append(t_ns)
            values.append(mm.odometry_to_ned(msg).position_ned_m[2])
        assert np.allclose(np.array(stamps) / 1e9, -np.array(values))   # down = -t
        assert bag.topics['/sensors/imu'] == ('sensor_msgs/msg/Imu', 0)


def test_existing_path_refused_untouched(tmp_path):
    path = tmp_path / 'bag'
    path.mkdir()
    (path / 'keep.txt').write_text('mine')
    with pytest.raises(BagExistsError, match='refusing to overwrite') as err:
        with SegmentedBagWriter(path, TOPICS):
            pass
    assert str(path) in str(err.value)
    assert [p.name for p in path.iterdir()] == ['keep.txt']
    assert (path / 'keep.txt').read_text() == 'mine'
    f = tmp_path / 'file'
    f.write_bytes(b'x')
    with pytest.raises(BagExistsError):
        SegmentedBagWriter(f, TOPICS).open()
    assert f.read_bytes() == b'x'


def test_writer_argument_checks(tmp_path):
    with pytest.raises(ValueError, match='QoS key'):
        SegmentedBagWriter(tmp_path / 'a', [('/x', 'std_msgs/msg/String', 'fast')])
    with pytest.raises(ValueError, match='not in the typestore'):
        SegmentedBagWriter(tmp_path / 'a', [('/x', 'no_msgs/msg/Nope', 'latched')])
    with pytest.raises(ValueError, match='segment_s'):
        SegmentedBagWriter(tmp_path / 'a', TOPICS, segment_s=0)
    with SegmentedBagWriter(tmp_path / 'b', TOPICS, fsync=False) as w:
        with pytest.raises(ValueError, match='not declared'):
            w.write('/other', 0, b'')
    assert not (tmp_path / 'a').exists()
    with open_bag(tmp_path / 'b') as bag:          # an empty bag is still a valid bag
        assert bag.message_count == 0 and len(bag.topics) == 4
    names = [t[0] for t in topics_from_table()]
    assert '/lockstep/tick' not in names and '/clock' in names and '/diagnostics' in names


CHILD = textwrap.dedent('''
    import os, signal, sys
    from airdrop_gnc.traces.writer import SegmentedBagWriter
    from msg_adapters import messages as mm
    from airdrop_gnc.traces.writer import default_typestore
    ts = default_typestore(); T = mm.rosbags_types(ts)
    path, storage, mode = sys.argv[1:4]
    w = SegmentedBagWriter(path, [('/sim/truth/odom', 'nav_msgs/msg/Odometry', 'lockstep')],
                           storage=storage, segment_s=1.0).open()
    for k in range(100000):
        t = k * 0.01
        m = mm.odometry_msg(T, t, [0, 0, -t], [0, 0, 0], [1, 0, 0, 0], [0, 0, 0])
        w.write('/sim/truth/odom', round(t * 1e9), bytes(ts.serialize_cdr(m, m.__msgtype__)))
        if k == 350:                       # 3 segments closed, the 4th half written
            if mode == 'sigkill':
                os.kill(os.getpid(), signal.SIGKILL)
            os._exit(3)
''')


@pytest.mark.parametrize('storage,mode', [('mcap', 'sigkill'), ('sqlite3', 'sigkill'),
                                          ('mcap', '_exit')])
def test_crash_keeps_closed_segments(tmp_path, storage, mode):
    path = tmp_path / 'bag'
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(Path(__file__).resolve().parents[3])] + sys.path))
    res = subprocess.run([sys.executable, '-c', CHILD, str(path), storage, mode], env=env,
                         capture_output=True, text=True, timeout=60)
    assert res.returncode == (-signal.SIGKILL if mode == 'sigkill' else 3), res.stderr
    assert (path / '.partial').is_dir()             # the open segment, left for forensics
    with open_bag(path) as bag:
        assert bag.complete is False
        stamps = sorted(t for _, t, _ in bag.raw_messages('/sim/truth/odom'))
    # everything before the open segment (t < 3 s), nothing lost in between;
    # at most segment_s of the 3.5 s written is missing
    assert stamps == [round(k * 0.01 * 1e9) for k in range(300)]


def test_topic_stats_finds_gap(tmp_path, kit):
    path = tmp_path / 'bag'
    _write(path, kit, 'mcap', t_end=6.0, dt=0.01, gap=(2.0, 3.2), segment_s=2.0)
    stats = topic_stats(path)
    odom = stats['/sim/truth/odom']
    assert odom['type'] == 'nav_msgs/msg/Odometry'
    assert odom['gaps'] == [[pytest.approx(2.0), pytest.approx(3.2)]]
    assert odom['count'] == 601 - 119
    assert odom['rate_hz'] == pytest.approx(481 / 6.0)
    assert stats['/clock']['gaps'] == [[pytest.approx(2.0), pytest.approx(3.2)]]
    assert stats['/sensors/imu'] == {'type': 'sensor_msgs/msg/Imu', 'count': 0,
                                     'rate_hz': None, 'gaps': []}
    # 100 Hz with a 0.3 s hole: > 3 periods but not > 0.5 s -> not a gap
    t = np.r_[np.arange(0, 2, 0.01), np.arange(2.3, 4, 0.01)]
    assert find_gaps(t) == []
    assert find_gaps(np.r_[np.arange(0, 2, 0.01), np.arange(2.6, 4, 0.01)]) == [
        [pytest.approx(1.99), pytest.approx(2.6)]]


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_truncated_storage_file(tmp_path, kit, storage):
    path = tmp_path / 'bag'
    _write(path, kit, storage)
    victim = sorted(p for p in path.iterdir() if p.name != 'metadata.yaml')[1]
    data = victim.read_bytes()
    victim.write_bytes(data[:len(data) // 2])
    with pytest.raises(BagCorruptError) as err:
        with open_bag(path) as bag:
            for _ in bag.raw_messages():
                pass
    assert str(path) in str(err.value)


def test_bad_metadata_and_paths(tmp_path, kit):
    path = tmp_path / 'bag'
    _write(path, kit, 'mcap')
    meta = path / 'metadata.yaml'
    good = meta.read_text()
    for garbage in ('{{{ not: yaml [', 'just a string\n', '', 'rosbag2_bagfile_information: 3\n'):
        meta.write_text(garbage)
        with pytest.raises(BagCorruptError, match='unreadable bag') as err:
            open_bag(path)
        assert str(path) in str(err.value)
    meta.write_text(good.replace('message_count: 346', 'message_count: 300'))
    with pytest.raises(BagCorruptError, match='lists 300 messages on /sim/truth/odom'):
        open_bag(path)
    meta.unlink()
    with pytest.raises(BagCorruptError, match='no metadata.yaml'):
        open_bag(path)
    with pytest.raises(BagNotFoundError, match='does not exist'):
        open_bag(tmp_path / 'nope')
    (tmp_path / 'x.txt').write_text('hi')
    with pytest.raises(BagCorruptError, match='not a rosbag2 bag'):
        open_bag(tmp_path / 'x.txt')


def test_hand_written_yaml_matches_ruamel():
    data = {'a': 1, 'b': 'x: "y"\n- z', 'c': [], 'd': {}, 'e': [{'f': True, 'g': None},
                                                             [1, 'two'], 'ü'],
            'h': {'i': {'j': [{'k': 2}]}}}
    assert YAML(typ='safe').load(_dump_yaml(data)) == data
