"""Crash-safe rosbag2 recording: a bag of closed segments that is valid at every moment.

rosbags' writers commit a storage file (the mcap summary, the sqlite transaction) only when
they are closed, so a recorder that is killed loses the whole bag.  `SegmentedBagWriter`
therefore rolls a new segment every ``segment_s`` of bag (sim) time: each segment is a
complete rosbags bag written in ``<path>/.partial/<name>_<i>/``; when it is closed its storage
file is moved to ``<path>/<name>_<i>.<ext>`` and ``<path>/metadata.yaml`` is rewritten
atomically (temp file + ``os.replace``) to describe all closed segments as one multi-file
rosbag2 bag, exactly like a bag that ``ros2 bag record`` split by duration.  After a
SIGKILL the bag holds everything up to the last closed segment (at most the last
``segment_s`` of bag time is lost; the segment that was open stays in ``.partial`` for
forensics); `close` (the SIGINT path) closes the open segment too and removes ``.partial``.

``metadata.yaml`` exists from `open` on (with no files until the first segment closes) and
carries ``custom_data['airdrop_gnc.complete']``: ``'false'`` while recording (or after a
crash), ``'true'`` after `close`.

Each segment storage file holds every topic's connection and type definition (from the
typestore), also for topics without messages in it; the metadata lists every topic (count
0 when empty) with its full offered QoS from the topic-table key (see
`airdrop_gnc.graph.topics`): ``'lockstep'`` reliable / transient-local / keep-last 200,
``'latched'`` reliable / transient-local / keep-last 1, ``'clock'`` reliable / volatile /
keep-last 10; deadline, lifespan and lease duration "infinite" written as rosbag2 does.
"""

from __future__ import annotations

import functools
import json
import math
import os
import shutil
from pathlib import Path
from typing import Iterable, Sequence

from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.rosbag2.metadata import dump_qos_v8, dump_qos_v9

from airdrop_gnc.graph import topics as tp
from airdrop_gnc.traces.errors import BagError, BagExistsError

__all__ = ['SegmentedBagWriter', 'qos_profile', 'topics_from_table', 'default_typestore',
           'QOS_KEYS', 'STORAGES', 'PARTIAL_DIR', 'COMPLETE_KEY']

#: rosbag2's "infinite" duration in metadata (rmw's RMW_DURATION_INFINITE as sec/nsec)
INFINITE = QosTime(9223372036, 854775807)
QOS_KEYS = ('lockstep', 'latched', 'clock')
STORAGES = {'mcap': (StoragePlugin.MCAP, '.mcap'), 'sqlite3': (StoragePlugin.SQLITE3, '.db3')}
PARTIAL_DIR = '.partial'
COMPLETE_KEY = 'airdrop_gnc.complete'


@functools.lru_cache(maxsize=1)
def default_typestore():
    """rosbags' Jazzy typestore (built once per process)."""
    from rosbags.typesys import Stores, get_typestore
    return get_typestore(Stores.ROS2_JAZZY)


def qos_profile(key: str) -> Qos:
    """The offered QoS of a topic-table QoS key, as a rosbags `Qos`."""
    if key not in QOS_KEYS:
        raise ValueError(f'QoS key must be one of {QOS_KEYS}, got {key!r}')
    durability = QosDurability.VOLATILE if key == 'clock' else QosDurability.TRANSIENT_LOCAL
    return Qos(QosHistory.KEEP_LAST, tp.QOS_DEPTH[key], QosReliability.RELIABLE, durability,
               INFINITE, INFINITE, QosLiveliness.AUTOMATIC, INFINITE, False)


def topics_from_table(names: Iterable[str] | None = None,
                      exclude: Iterable[str] = tp.HANDSHAKE) -> list[tuple[str, str, str]]:
    """(name, type, qos key) of the topic table (`airdrop_gnc.graph.topics.TOPICS`), for
    `SegmentedBagWriter`; ``names`` selects (in table order), the lockstep handshake topics
    are left out unless named."""
    wanted = None if names is None else set(names)
    if wanted is not None:
        unknown = wanted - set(tp.BY_NAME)
        if unknown:
            raise ValueError(f'not in the topic table: {sorted(unknown)}')
    skip = set(exclude) - (wanted or set())
    return [(t.name, t.type, t.qos) for t in tp.TOPICS
            if (wanted is None or t.name in wanted) and t.name not in skip]


def _yaml_scalar(v) -> str:
    if v is None:
        return 'null'
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, int):
        return str(v)
    # a JSON string is a valid YAML double-quoted scalar (non-ASCII escaped as \\uXXXX)
    return json.dumps(str(v))


def _yaml_leaf(v) -> str:
    if isinstance(v, dict):
        return '{}'
    if isinstance(v, list):
        return '[]'
    return _yaml_scalar(v)


def _yaml_lines(data, indent: int, out: list[str]) -> None:
    pad = ' ' * indent
    if isinstance(data, dict):
        for k, v in data.items():
            if isinstance(v, (dict, list)) and v:
                out.append(f'{pad}{k}:')
                _yaml_lines(v, indent + 2, out)
            else:
                out.append(f'{pad}{k}: {_yaml_leaf(v)}')
    else:
        for v in data:
            if isinstance(v, (dict, list)) and v:
                sub: list[str] = []
                _yaml_lines(v, indent + 2, sub)
                sub[0] = f'{pad}- ' + sub[0][indent + 2:]
                out.extend(sub)
            else:
                out.append(f'{pad}- {_yaml_leaf(v)}')


def _dump_yaml(data) -> str:
    """Block-style YAML of nested dicts / lists / str / int / bool / None.

    Written by hand: ruamel's emitter costs ~10 ms per topic, too much for a rewrite per
    segment.  The result is checked against ruamel in the tests.
    """
    out: list[str] = []
    _yaml_lines(data, 0, out)
    return '\n'.join(out) + '\n'


def _write_atomic(path: Path, text: str, fsync: bool) -> None:
    tmp = path.with_name(path.name + '.tmp')
    with open(tmp, 'w', encoding='utf8') as f:
        f.write(text)
        if fsync:
            f.flush()
            os.fsync(f.fileno())
    os.replace(tmp, path)


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


class _Segment:
    """One open segment: a rosbags Writer in the .partial directory."""

    def __init__(self, owner: 'SegmentedBagWriter', index: int, start_ns: int):
        self.index = index
        self.name = f'{owner.path.name}_{index}'
        self.dir = owner.path / PARTIAL_DIR / self.name
        self.end_ns = start_ns
        self.writer = Writer(self.dir, version=owner.version,
                             storage_plugin=STORAGES[owner.storage][0])
        self.writer.open()
        self.connections = {}
        for name, (msgtype, msgdef, rihs01, qos) in owner._topic_info.items():
            self.connections[name] = self.writer.add_connection(
                name, msgtype, msgdef=msgdef, rihs01=rihs01, serialization_format='cdr',
                offered_qos_profiles=[qos])
        self.counts = dict.fromkeys(owner._topic_info, 0)
        self.min_ns = 2 ** 63 - 1
        self.max_ns = 0

    @property
    def message_count(self) -> int:
        return sum(self.counts.values())


class SegmentedBagWriter:
    """Write a rosbag2 bag at ``path`` in segments of ``segment_s`` bag time (crash safe).

    Args:
        path: the bag directory; it must not exist (`BagExistsError`, never overwritten).
        topics: (name, type 'pkg/msg/Name', qos key 'lockstep' | 'latched' | 'clock') of
            every topic that may be written (`topics_from_table` builds it); all are listed
            in the bag, with count 0 if nothing is written.
        storage: 'mcap' (default) or 'sqlite3'.
        segment_s: bag time per segment [s]; a new segment starts at the first message at
            or after ``t0 + k * segment_s`` (t0 = first stamp written).
        version: rosbag2 metadata version, 8 (Jazzy's, default) or 9.
        typestore: rosbags typestore with the topic types (default: Jazzy's).
        fsync: fsync storage files and metadata when a segment closes (survives power loss
            too, not only a killed process).
        custom_data: str -> str recorded in the metadata's custom_data.

    Use as a context manager (or call `open` and `close`).  `write` takes the serialised CDR
    bytes (as a raw rclpy subscription delivers them) with the sim-time stamp [ns].
    """

    def __init__(self, path, topics: Sequence[tuple[str, str, str]], *, storage: str = 'mcap',
                 segment_s: float = 1.0, version: int = 8, typestore=None, fsync: bool = True,
                 custom_data: dict[str, str] | None = None):
        self.path = Path(path)
        if storage not in STORAGES:
            raise ValueError(f'storage must be one of {tuple(STORAGES)}, got {storage!r}')
        if version not in (8, 9):
            raise ValueError(f'version must be 8 or 9, got {version!r}')
        if (isinstance(segment_s, bool) or not isinstance(segment_s, (int, float))
                or not math.isfinite(segment_s) or segment_s <= 0.0):
            raise ValueError(f'segment_s must be a finite number > 0, got {segment_s!r}')
        self.storage = storage
        self.segment_s = float(segment_s)
        self.version = version
        self.fsync = fsync
        self.custom_data = {str(k): str(v) for k, v in (custom_data or {}).items()}
        self._typestore = typestore if typestore is not None else default_typestore()
        self._topic_info: dict[str, tuple] = {}
        self._qos_text: dict[str, object] = {}      # metadata form of each offered QoS
        for entry in topics:
            try:
                name, msgtype, qos_key = entry
            except (TypeError, ValueError):
                raise ValueError(f'a topic must be (name, type, qos key), got {entry!r}') from None
            if not isinstance(name, str) or not name.startswith('/'):
                raise ValueError(f'topic name must be an absolute name, got {name!r}')
            if name in self._topic_info:
                raise ValueError(f'topic {name} listed twice')
            if msgtype not in self._typestore.types:
                raise ValueError(f'topic {name}: type {msgtype!r} is not in the typestore')
            msgdef, _ = self._typestore.generate_msgdef(msgtype, ros_version=2)
            rihs01 = self._typestore.hash_rihs01(msgtype)
            qos = qos_profile(qos_key)
            self._topic_info[name] = (msgtype, msgdef, rihs01, qos)
            self._qos_text[name] = (dump_qos_v9 if version >= 9 else dump_qos_v8)([qos])
        if not self._topic_info:
            raise ValueError('no topics to record')
        self._segment_ns = max(1, round(self.segment_s * 1e9))
        self._open = False
        self._closed = False
        self._t0_ns: int | None = None
        self._segment: _Segment | None = None
        self._next_index = 0
        self._files: list[dict] = []        # closed segments, in order
        self._counts = dict.fromkeys(self._topic_info, 0)
        self.dropped = 0                    # messages lost to failed segments

    # ------------------------------------------------------------------ state

    @property
    def topics(self) -> tuple[str, ...]:
        return tuple(self._topic_info)

    @property
    def closed_segments(self) -> int:
        return len(self._files)

    @property
    def message_counts(self) -> dict[str, int]:
        """Messages per topic written so far (closed and open segment)."""
        out = dict(self._counts)
        if self._segment is not None:
            for k, v in self._segment.counts.items():
                out[k] += v
        return out

    # ------------------------------------------------------------------ lifecycle

    def open(self) -> 'SegmentedBagWriter':
        if self._open or self._closed:
            raise BagError(self.path, 'writer was opened already')
        if self.path.exists() or self.path.is_symlink():
            raise BagExistsError(self.path)
        try:
            self.path.mkdir(parents=True)
        except FileExistsError:
            raise BagExistsError(self.path) from None
        (self.path / PARTIAL_DIR).mkdir()
        self._open = True
        self._write_metadata(complete=False)
        return self

    def write(self, topic: str, t_ns: int, rawdata: bytes) -> None:
        """Record one serialised message of ``topic`` stamped ``t_ns`` (sim time) [ns]."""
        if not self._open:
            raise BagError(self.path, 'writer is not open' if not self._closed
                           else 'writer is closed')
        if topic not in self._topic_info:
            raise ValueError(f'{self.path}: topic {topic!r} was not declared to the writer')
        if isinstance(t_ns, bool) or not isinstance(t_ns, int):
            try:
                if int(t_ns) != t_ns:
                    raise ValueError
                t_ns = int(t_ns)
            except (TypeError, ValueError, OverflowError):
                raise ValueError(f'{self.path}: t_ns must be an integer [ns], '
                                 f'got {t_ns!r}') from None
        if not 0 <= t_ns < 2 ** 63:
            raise ValueError(f'{self.path}: t_ns must be in [0, 2**63), got {t_ns}')
        if self._t0_ns is None:
            self._t0_ns = t_ns
        seg = self._segment
        if seg is not None and t_ns >= seg.end_ns:
            self.roll()
            seg = None
        if seg is None:
            seg = self._start_segment(t_ns)
        seg.writer.write(seg.connections[topic], t_ns, rawdata)
        seg.counts[topic] += 1
        seg.min_ns = min(seg.min_ns, t_ns)
        seg.max_ns = max(seg.max_ns, t_ns)

    def roll(self) -> None:
        """Close the open segment now (if any); the next message starts a new one.

        A recorder may call this on a wall-clock timer so that a paused simulation does not
        keep an open segment indefinitely.
        """
        seg, self._segment = self._segment, None
        if seg is None:
            return
        if seg.message_count == 0:
            seg.writer.abort()
            shutil.rmtree(seg.dir, ignore_errors=True)
            return
        try:
            seg.writer.close()
            ext = STORAGES[self.storage][1]
            src = seg.dir / f'{seg.name}{ext}'
            dst = self.path / src.name
            if self.fsync:
                with open(src, 'rb+') as f:
                    os.fsync(f.fileno())
            os.replace(src, dst)
            shutil.rmtree(seg.dir, ignore_errors=True)
        except Exception as err:
            self.dropped += seg.message_count
            raise BagError(self.path, f'could not close segment {seg.name}: {err}') from err
        self._files.append({'path': dst.name, 'start': seg.min_ns,
                            'duration': seg.max_ns - seg.min_ns,
                            'count': seg.message_count})
        for k, v in seg.counts.items():
            self._counts[k] += v
        self._write_metadata(complete=False)

    def close(self) -> None:
        """Close the open segment and mark the bag complete (idempotent)."""
        if not self._open:
            return
        try:
            self.roll()
        finally:
            self._open = False
            self._closed = True
            self._write_metadata(complete=True)
            shutil.rmtree(self.path / PARTIAL_DIR, ignore_errors=True)

    def __enter__(self) -> 'SegmentedBagWriter':
        return self.open()

    def __exit__(self, exc_type, exc, tb) -> bool:
        # keep what was recorded also when the with-block fails
        self.close()
        return False

    # ------------------------------------------------------------------ internals

    def _start_segment(self, t_ns: int) -> _Segment:
        k = (t_ns - self._t0_ns) // self._segment_ns if t_ns >= self._t0_ns else 0
        seg = _Segment(self, self._next_index, t_ns)
        seg.end_ns = self._t0_ns + (k + 1) * self._segment_ns
        self._next_index += 1
        self._segment = seg
        return seg

    def _write_metadata(self, complete: bool) -> None:
        files = self._files
        if files:
            start = min(f['start'] for f in files)
            end = max(f['start'] + f['duration'] for f in files)
        else:
            start = end = 0
        custom = dict(self.custom_data)
        custom[COMPLETE_KEY] = 'true' if complete else 'false'
        custom['airdrop_gnc.segment_s'] = repr(self.segment_s)
        info = {
            'version': self.version,
            'storage_identifier': self.storage,
            'relative_file_paths': [f['path'] for f in files],
            'duration': {'nanoseconds': end - start},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': sum(f['count'] for f in files),
            'topics_with_message_count': [
                {'topic_metadata': {'name': name, 'type': msgtype,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': self._qos_text[name],
                                    'type_description_hash': rihs01},
                 'message_count': self._counts[name]}
                for name, (msgtype, _, rihs01, _) in self._topic_info.items()],
            'compression_format': '',
            'compression_mode': '',
            'files': [{'path': f['path'],
                       'starting_time': {'nanoseconds_since_epoch': f['start']},
                       'duration': {'nanoseconds': f['duration']},
                       'message_count': f['count']} for f in files],
            'custom_data': custom,
            'ros_distro': 'jazzy',
        }
        _write_atomic(self.path / 'metadata.yaml',
                      _dump_yaml({'rosbag2_bagfile_information': info}), self.fsync)
        if self.fsync:
            _fsync_dir(self.path)
