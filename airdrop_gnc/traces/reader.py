"""Checked reading of rosbag2 bags (directory, or a single .mcap / .db3 file).

`open_bag` turns every way a bag can be unreadable into a `BagError` with a message naming
the path: `BagNotFoundError` (no such path), `BagCorruptError` (not a bag, unreadable or
inconsistent metadata, truncated or corrupt storage file, undecodable message).  After
opening, the per-topic counts of the storage files are compared with the metadata's, so a
storage file that lost messages is caught before any analysis.
"""

from __future__ import annotations

from pathlib import Path
from typing import Iterable, Iterator

import numpy as np

from airdrop_gnc.traces.errors import BagCorruptError, BagError, BagNotFoundError
from airdrop_gnc.traces.writer import COMPLETE_KEY, default_typestore

__all__ = ['Bag', 'open_bag', 'topic_stats', 'find_gaps', 'GAP_FACTOR', 'GAP_MIN_S']

GAP_FACTOR = 3.0    # a gap is an interval longer than this many median periods ...
GAP_MIN_S = 0.5     # ... and longer than this [s]


class Bag:
    """An open bag: topics, counts and (deserialised) messages.  Use `open_bag`."""

    def __init__(self, path, reader, typestore):
        self.path = Path(path)
        self._reader = reader
        self.typestore = typestore

    # ------------------------------------------------------------------ metadata

    @property
    def topics(self) -> dict[str, tuple[str, int]]:
        """{name: (type, message count)} of every topic listed in the bag."""
        return {name: (info.msgtype, info.msgcount)
                for name, info in self._reader.topics.items()}

    @property
    def message_count(self) -> int:
        return self._reader.message_count

    @property
    def start_ns(self) -> int | None:
        return self._reader.start_time if self._reader.message_count else None

    @property
    def duration_s(self) -> float:
        return max(0, self._reader.duration - 1) / 1e9 if self._reader.message_count else 0.0

    @property
    def complete(self) -> bool | None:
        """True if a `SegmentedBagWriter` closed the bag, False if it was cut off (crash),
        None if another tool wrote it."""
        custom = getattr(self._reader.storage, 'metadata', None)
        custom = getattr(custom, 'custom', None) or {}
        flag = custom.get(COMPLETE_KEY)
        return None if flag is None else flag == 'true'

    def qos(self, topic: str):
        """The offered QoS profiles (rosbags `Qos` list) of ``topic``."""
        for c in self._reader.connections:
            if c.topic == topic:
                return list(c.ext.offered_qos_profiles)
        raise KeyError(topic)

    # ------------------------------------------------------------------ messages

    def _connections(self, topics):
        if topics is None:
            return list(self._reader.connections)
        topics = [topics] if isinstance(topics, str) else list(topics)
        listed = {c.topic for c in self._reader.connections}
        unknown = [t for t in topics if t not in listed]
        if unknown:
            raise KeyError(f'{self.path}: no topic(s) {unknown} in the bag')
        return [c for c in self._reader.connections if c.topic in set(topics)]

    def raw_messages(self, topics: str | Iterable[str] | None = None
                     ) -> Iterator[tuple[str, int, bytes]]:
        """(topic, bag stamp [ns], CDR bytes) in file order (time order within a file)."""
        conns = self._connections(topics)
        if not conns:
            return
        it = self._reader.messages(connections=conns)
        while True:
            try:
                conn, t_ns, raw = next(it)
            except StopIteration:
                return
            except BagError:
                raise
            except Exception as err:
                raise BagCorruptError(self.path, f'cannot read messages: {err}') from err
            yield conn.topic, t_ns, raw

    def messages(self, topics: str | Iterable[str] | None = None
                 ) -> Iterator[tuple[str, int, object]]:
        """(topic, bag stamp [ns], deserialised rosbags message)."""
        types = {c.topic: c.msgtype for c in self._reader.connections}
        for topic, t_ns, raw in self.raw_messages(topics):
            try:
                msg = self.typestore.deserialize_cdr(raw, types[topic])
            except Exception as err:
                raise BagCorruptError(self.path, f'message on {topic} at {t_ns} ns does not '
                                      f'decode as {types[topic]}: {err}') from err
            yield topic, t_ns, msg

    def stamps_ns(self, topic: str) -> np.ndarray:
        """Bag stamps [ns] of ``topic``, sorted."""
        return np.sort(np.fromiter((t for _, t, _ in self.raw_messages(topic)), dtype=np.int64))

    # ------------------------------------------------------------------ lifecycle

    def close(self) -> None:
        if self._reader is not None and self._reader.is_open:
            self._reader.close()

    def __enter__(self) -> 'Bag':
        return self

    def __exit__(self, *exc) -> bool:
        self.close()
        return False


def _register_missing_types(reader, typestore):
    """Register message types the bag defines but the typestore lacks (custom types)."""
    from rosbags.interfaces import MessageDefinitionFormat
    from rosbags.typesys import get_types_from_idl, get_types_from_msg
    add = {}
    for c in reader.connections:
        if c.msgtype in typestore.types or c.msgtype in add:
            continue
        if c.msgdef.format == MessageDefinitionFormat.MSG:
            add.update(get_types_from_msg(c.msgdef.data, c.msgtype))
        elif c.msgdef.format == MessageDefinitionFormat.IDL:
            add.update(get_types_from_idl(c.msgdef.data))
    if add:
        typestore.register(add)


def open_bag(path, *, typestore=None) -> Bag:
    """Open and check a bag; raises `BagNotFoundError` / `BagCorruptError` naming the path."""
    from rosbags.rosbag2 import Reader
    path = Path(path)
    if not path.exists():
        raise BagNotFoundError(path)
    if path.is_dir() and not (path / 'metadata.yaml').is_file():
        raise BagCorruptError(path, 'not a rosbag2 bag: the directory has no metadata.yaml')
    if path.is_file() and path.suffix not in ('.mcap', '.db3'):
        raise BagCorruptError(path, 'not a rosbag2 bag: expected a directory with '
                              'metadata.yaml, or a .mcap / .db3 file')
    try:
        reader = Reader(path)
        reader.open()
    except PermissionError as err:
        raise BagCorruptError(path, f'cannot read the bag: {err}') from err
    except Exception as err:
        raise BagCorruptError(path, f'unreadable bag: {err}') from err
    try:
        _check_counts(path, reader)
        if typestore is None:
            from rosbags.typesys import Stores, get_typestore
            typestore = (get_typestore(Stores.ROS2_JAZZY)
                         if any(c.msgtype not in default_typestore().types
                                for c in reader.connections) else default_typestore())
        _register_missing_types(reader, typestore)
    except BaseException:
        reader.close()
        raise
    return Bag(path, reader, typestore)


def _check_counts(path: Path, reader) -> None:
    storages = getattr(reader.storage, 'storages', None)
    if storages is None:          # a single storage file: no metadata to disagree with
        return
    stored: dict[str, int] = {}
    for s in storages:
        for c in s.connections:
            stored[c.topic] = stored.get(c.topic, 0) + c.msgcount
    for c in reader.connections:
        have = stored.get(c.topic, 0)
        if have != c.msgcount:
            raise BagCorruptError(path, f'metadata.yaml lists {c.msgcount} messages on '
                                  f'{c.topic}, the storage files hold {have}')


def find_gaps(t_s, factor: float = GAP_FACTOR, min_s: float = GAP_MIN_S) -> list[list[float]]:
    """[[t_start, t_end], ...] of the intervals between consecutive stamps that are longer
    than ``factor`` x the median period and longer than ``min_s``."""
    t = np.sort(np.asarray(t_s, dtype=float))
    if t.size < 3:
        return []
    dt = np.diff(t)
    positive = dt[dt > 0]
    if positive.size == 0:
        return []
    median = float(np.median(positive))
    limit = max(factor * median, min_s)
    idx = np.nonzero(dt > limit)[0]
    return [[float(t[i]), float(t[i + 1])] for i in idx]


def topic_stats(bag) -> dict[str, dict]:
    """{topic: {"type", "count", "rate_hz", "gaps"}} from the bag stamps (sim time).

    ``bag`` is a `Bag` or a path.  ``rate_hz`` is (count - 1) / span (None for fewer than
    two messages or a zero span); ``gaps`` as `find_gaps`, in seconds of bag time.
    """
    if not isinstance(bag, Bag):
        with open_bag(bag) as b:
            return topic_stats(b)
    stamps: dict[str, list[int]] = {name: [] for name in bag.topics}
    for topic, t_ns, _ in bag.raw_messages():
        stamps[topic].append(t_ns)
    out = {}
    for name, (msgtype, _) in sorted(bag.topics.items()):
        t = np.sort(np.asarray(stamps[name], dtype=np.int64)) / 1e9
        span = float(t[-1] - t[0]) if t.size >= 2 else 0.0
        out[name] = {'type': msgtype, 'count': int(t.size),
                     'rate_hz': (t.size - 1) / span if span > 0 else None,
                     'gaps': find_gaps(t)}
    return out
