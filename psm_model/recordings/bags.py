"""ROS 1 ``.bag`` files and ROS 2 bags (folders, ``.db3``, ``.mcap``) through ``rosbags``.

``rosbags`` (pure Python, no ROS needed) is the optional extra ``bags``:
``pip install 'psm-model[bags]'``; without it, a bag gives one line naming the extra. Times
are the messages' header stamps [s], the receive time where a stamp is zero. A bag that the
library cannot parse (truncated, corrupt, not a bag) is one line naming the file. Messages are
decoded with rosbags' standard ROS 1 (Noetic) or ROS 2 (Humble) types, never with the
definitions a bag carries (which rosbags would compile into code).
"""

from __future__ import annotations

import importlib
import logging
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from psm_model import _files
from psm_model.errors import InputFileError
from psm_model.recordings.bag_bounds import check_counts, check_ros1_records
from psm_model.recordings.bounds import check_joint_values
from psm_model.recordings.joint_log import RecordedJoints
from psm_model.recordings.names import canonical_joints
from psm_model.recordings.topics import JointStream, merge, select_topics

logger = logging.getLogger(__name__)

JOINT_STATE = "sensor_msgs/msg/JointState"
EXTRA_HINT = "reading ROS bags needs the rosbags package: pip install 'psm-model[bags]'"
#: Largest bag read [bytes] (a byte limit like the CSVs'; --max-bytes raises it).
MAX_BAG_BYTES = 8 * 1024 ** 3
#: Messages a topic's buffers hold at first (they double as the messages come).
_FIRST_ROWS = 4096


@dataclass
class TopicSummary:
    """One topic of a bag: name, message type, message count, receive times [s]."""

    name: str
    msgtype: str
    count: int
    receive_times: np.ndarray | None = None


def available() -> bool:
    """Whether rosbags can be imported."""
    try:
        importlib.import_module("rosbags")
    except ImportError:
        return False
    return True


def _size(path: Path) -> int:
    if path.is_dir():
        return sum(p.stat().st_size for p in path.iterdir() if p.is_file())
    return path.stat().st_size


class _Bag:
    """A bag open for reading: its connections, raw messages, and the deserializer of the ROS
    generation's standard types (``rosbags``' own typestore: the definitions a bag carries are
    never compiled, so nothing from the file becomes code)."""

    def __init__(self, path: Path):
        from rosbags.rosbag1 import Reader as Reader1
        from rosbags.rosbag2 import Reader as Reader2
        from rosbags.typesys import Stores, get_typestore

        self.ros1 = path.suffix == ".bag"
        self.reader = Reader1(path) if self.ros1 else Reader2(path)
        typestore = get_typestore(Stores.ROS1_NOETIC if self.ros1 else Stores.ROS2_HUMBLE)
        self.deserialize_raw = typestore.deserialize_ros1 if self.ros1 else typestore.deserialize_cdr

    @property
    def connections(self):
        return list(self.reader.connections)

    @property
    def start_time(self) -> int:
        return int(self.reader.start_time)

    def messages(self, connections=None):
        return self.reader.messages(connections=connections or self.connections)

    def deserialize(self, raw, msgtype: str):
        return self.deserialize_raw(raw, msgtype)

    def close(self) -> None:
        self.reader.close()


def _open(path: Path, max_bytes: int | None) -> _Bag:
    """The bag at ``path``, open.

    Raises:
        InputFileError: rosbags missing, the bag too large, or unreadable.
    """
    if not available():
        raise InputFileError(path, None, EXTRA_HINT)
    limit = MAX_BAG_BYTES if max_bytes is None else max_bytes
    size = _size(path)
    if size > limit:
        raise InputFileError(path, None, f"{size:,} bytes, larger than {limit:,}, the limit for a bag (--max-bytes)")
    if path.suffix == ".bag" and path.is_file():
        check_ros1_records(path)
    bag = _guard(path, _Bag, path)
    _guard(path, bag.reader.open)
    counts: dict[str, int] = {}
    for connection in bag.connections:
        counts[connection.topic] = counts.get(connection.topic, 0) + int(connection.msgcount)
    try:
        check_counts(path, counts, size)
    except InputFileError:
        bag.close()
        raise
    return bag


def _bag_error(path: Path, exc: Exception) -> InputFileError:
    text = str(exc).strip()
    text = _files.escape_text(text.splitlines()[0] if text else type(exc).__name__)
    return InputFileError(path, None, f"cannot read the bag (truncated or corrupt?): {text[:200]}")


def _guard(path: Path, action, *args):
    """``action(*args)``, any failure of the bag library on the file's bytes as one line."""
    try:
        return action(*args)
    except (MemoryError, KeyboardInterrupt, InputFileError):
        raise
    except Exception as exc:  # the parser's error on a truncated or corrupt file, of whatever class
        raise _bag_error(path, exc) from None


def _messages(path: Path, reader, connections=None):
    """The bag's ``(connection, receive time [ns], raw bytes)``, read lazily, failures as one line."""
    iterator = _guard(path, lambda: iter(reader.messages(connections=connections or reader.connections)))
    while True:
        try:
            item = next(iterator)
        except StopIteration:
            return
        except (MemoryError, KeyboardInterrupt):
            raise
        except Exception as exc:  # as in _guard
            raise _bag_error(path, exc) from None
        yield item


def summaries(path: Path, max_bytes: int | None = None, receive_times: bool = False) -> list[TopicSummary]:
    """Every topic of a bag: type and count (and receive times when asked)."""
    reader = _open(path, max_bytes)
    try:
        found: dict[str, TopicSummary] = {}
        for connection in reader.connections:
            summary = found.setdefault(connection.topic, TopicSummary(connection.topic, connection.msgtype, 0))
            summary.count += int(connection.msgcount)
        if receive_times:
            stamps: dict[str, list[int]] = {name: [] for name in found}
            for connection, stamp, _ in _messages(path, reader):
                stamps[connection.topic].append(stamp)
            for name, values in stamps.items():
                found[name].receive_times = np.sort(np.array(values, dtype=np.int64)) * 1e-9
        return sorted(found.values(), key=lambda s: s.name)
    finally:
        reader.close()


def _stream(path: Path, reader, connections, topic: str, origin: int, progress=None) -> JointStream:
    """Every message of a JointState topic as a stream (header stamps, receive time where zero),
    its times in seconds after ``origin`` [ns]; ``progress(text)`` is told every 10,000 messages."""
    capacity = sum(int(c.msgcount) for c in connections)
    stamps = np.zeros(min(capacity, _FIRST_ROWS), dtype=np.int64)  # grown as read: the count is the bag's word
    arrays: dict[str, np.ndarray | None] = {}
    names: list[str] | None = None
    count = 0
    for connection, received, raw in _messages(path, reader, connections):
        message = _guard(path, reader.deserialize, raw, connection.msgtype)
        if count == capacity:
            raise InputFileError(path, None, f"{topic}: more messages than the bag's index counts ({capacity:,})")
        stamp = int(message.header.stamp.sec) * 1_000_000_000 + int(message.header.stamp.nanosec)
        if count == len(stamps):
            stamps, arrays = _grown(stamps, arrays, capacity)
        stamps[count] = stamp if stamp else received
        if names is None:
            names = list(message.name)
            width = len(message.position)
            arrays = {name: np.zeros((len(stamps), width)) for name in ("position", "velocity", "effort")}
        for field, values in arrays.items():
            row = getattr(message, field)
            if values is None:
                continue
            if len(row) != width:
                if field == "position":
                    raise InputFileError(path, None, f"{topic}: message {count} has {len(row)} positions, the first "
                                         f"had {width}")
                arrays[field] = None  # not in every message: not recorded
                continue
            values[count] = row
        count += 1
        if progress is not None and count % 10_000 == 0:
            progress(f"reading {topic}: {100 * count // capacity}%")
    if names is None:
        raise InputFileError(path, None, f"the topic {topic} has no messages")
    joints = canonical_joints(names) if names else canonical_joints(_default_names(topic, width))
    t = stamps[:count] - origin  # integer nanoseconds first: a float of 1.7e18 ns loses them
    picked = {field: None if values is None else values[:count] for field, values in arrays.items()}
    position = picked["position"]
    assert position is not None
    check_joint_values(path, picked, joints, None, "message", topic)
    return JointStream(topic=topic, stamps=t * 1e-9, joints=joints, position=position,
                       velocity=picked["velocity"], effort=picked["effort"])


def _grown(stamps: np.ndarray, arrays: dict, capacity: int) -> tuple[np.ndarray, dict]:
    """The stream's buffers with room for twice as many messages (at most ``capacity``)."""
    rows = min(capacity, 2 * len(stamps))

    def grow(values):
        if values is None:
            return None
        out = np.zeros((rows,) + values.shape[1:], dtype=values.dtype)
        out[:len(values)] = values
        return out

    return grow(stamps), {name: grow(values) for name, values in arrays.items()}


def _default_names(topic: str, width: int) -> list[str]:
    from psm_model.constants import PSM_JOINTS

    return ["jaw"] if width == 1 and "jaw" in topic else list(PSM_JOINTS[:width])


def _first_joints(path: Path, reader, connections) -> list[str | None]:
    for connection, _, raw in _messages(path, reader, connections):
        message = _guard(path, reader.deserialize, raw, connection.msgtype)
        names = list(message.name) or _default_names(connection.topic, len(message.position))
        try:
            return canonical_joints(names)
        except ValueError as exc:
            raise InputFileError(path, None, f"{connection.topic}: {exc}") from None
    return []


def read_bag(path: Path, topic: str | None = None, jaw_topic: str | None = None,
             max_bytes: int | None = None, progress=None) -> RecordedJoints:
    """The arm's (and jaw's) joint states of a bag as one joint log (see the module docstring);
    ``progress(text)``, if given, hears how far the reading is.

    Raises:
        InputFileError: rosbags missing, an unreadable bag, no or several arm topics, a wrong
            ``--topic`` / ``--jaw-topic`` (the message lists the topics).
    """
    reader = _open(path, max_bytes)
    try:
        by_topic: dict[str, list] = {}
        for connection in reader.connections:
            by_topic.setdefault(connection.topic, []).append(connection)
        all_topics = {name: connections[0].msgtype for name, connections in by_topic.items()}
        joint_topics = {name: _first_joints(path, reader, connections) for name, connections in by_topic.items()
                        if connections[0].msgtype == JOINT_STATE}
        arm, jaw = select_topics(path, joint_topics, all_topics, topic, jaw_topic)
        origin = _guard(path, lambda: reader.start_time)
        arm_stream = _stream(path, reader, by_topic[arm], arm, origin, progress)
        jaw_stream = _stream(path, reader, by_topic[jaw], jaw, origin, progress) if jaw is not None else None
    finally:
        reader.close()
    kind = "ros1" if path.suffix == ".bag" else "ros2"
    log = merge(arm_stream, jaw_stream, path, kind)
    logger.info("%s: read %s", path, log.source)
    return log
