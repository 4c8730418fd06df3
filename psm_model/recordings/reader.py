"""One entry point for every recording: find the container, read it into a :class:`RecordedJoints`.

Containers, recognised by their first bytes (a folder by what it holds):

- ROS 1 bag (``#ROSBAG V2.0``, a ``.bag`` file), ROS 2 bag (a folder with ``metadata.yaml``,
  or a ``.db3`` SQLite or ``.mcap`` file): :mod:`psm_model.recordings.bags`;
- the dVRK's CSV exports (``# Topic:`` lines, ``timestamp`` / ``%time`` and ``position.0``
  columns): :mod:`psm_model.recordings.dvrk_csv`;
- anything else, including a pipe or stdin: psm-model's CSV, :mod:`psm_model.recordings.own_csv`.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from psm_model.errors import InputFileError
from psm_model.recordings import bags
from psm_model.recordings.bag_bounds import ROS1_MAGIC
from psm_model.recordings.bounds import check_joint_values
from psm_model.recordings.dvrk_csv import looks_like_dvrk_csv, read_dvrk_csv
from psm_model.recordings.joint_log import RecordedJoints
from psm_model.recordings.own_csv import read_own_csv
from psm_model.recordings.timebase import TIME_UNITS, detect_time_unit
from psm_model.recordings.topics import JointStream, merge, select_topics

SQLITE_MAGIC = b"SQLite format 3\x00"
MCAP_MAGIC = b"\x89MCAP0\r\n"
BAG_SUFFIXES = {".bag": "ros1", ".db3": "ros2", ".mcap": "ros2"}


@dataclass
class ReadOptions:
    """How to read a recording (the ``--topic`` ... options).

    Attributes:
        topic, jaw_topic: the arm's and the jaw's JointState topics (None: found).
        time_unit: a CSV time column's unit (None: detected).
        max_bytes: the largest input read [bytes] (None: the default of its kind).
    """

    topic: str | None = None
    jaw_topic: str | None = None
    time_unit: str | None = None
    max_bytes: int | None = None


def container(path: str | os.PathLike) -> str:
    """``"ros1"``, ``"ros2"``, ``"dvrk-csv"`` or ``"csv"`` (see the module docstring).

    Raises:
        InputFileError: a bag whose name and content disagree (rosbags tells them by the name).
    """
    text = os.fspath(path)
    if text == "-" or not os.path.exists(text):
        return "csv"
    if os.path.isdir(text):
        return "ros2" if os.path.isfile(os.path.join(text, "metadata.yaml")) else "csv"
    if not os.path.isfile(text):
        return "csv"  # a FIFO or device: the CSV reader's input policy decides
    with open(text, "rb") as handle:
        head = handle.read(4096)
    kind = ("ros1" if head.startswith(ROS1_MAGIC) else "ros2" if head.startswith((SQLITE_MAGIC, MCAP_MAGIC))
            else None)
    suffix = Path(text).suffix.lower()
    if kind is not None:
        wanted = ".bag" if kind == "ros1" else ".db3" if head.startswith(SQLITE_MAGIC) else ".mcap"
        if suffix != wanted:
            generation = "ROS 1" if kind == "ros1" else "ROS 2"
            raise InputFileError(text, None, f"a {generation} bag named {suffix or 'without a suffix'}: name it "
                                 f"*{wanted} (the bag reader goes by the name)")
        return kind
    if suffix in BAG_SUFFIXES:
        return BAG_SUFFIXES[suffix]  # named as a bag: the bag reader says what is wrong with it
    return "dvrk-csv" if looks_like_dvrk_csv(head.decode("utf-8", "replace")) else "csv"


def read_recording(path: str | os.PathLike, options: ReadOptions | None = None, progress=None) -> RecordedJoints:
    """Read any recording (see the module docstring) into one joint log on its own stamps;
    ``progress(text)``, if given, hears how far a bag's reading is.

    Raises:
        InputFileError: one line naming the file for any problem of the container or content.
    """
    options = options or ReadOptions()
    kind = container(path)
    if kind in ("ros1", "ros2"):
        if options.time_unit is not None:
            raise InputFileError(path, None, "--time-unit applies to CSV time columns; a bag's stamps are nanoseconds")
        return bags.read_bag(Path(path), options.topic, options.jaw_topic, options.max_bytes, progress)
    if kind == "dvrk-csv":
        return read_dvrk_recording(Path(path), options)
    if options.topic is not None or options.jaw_topic is not None:
        raise InputFileError(path, None, "--topic and --jaw-topic choose the topics of a bag or a dVRK CSV export; "
                             "this is a plain joints CSV")
    return read_own_csv(path, options.time_unit, max_bytes=options.max_bytes)


def read_dvrk_recording(path: Path, options: ReadOptions) -> RecordedJoints:
    """A dVRK CSV export's arm (and jaw) topic as one joint log."""
    sections = {section.name: section for section in read_dvrk_csv(path, options.max_bytes)}
    try:
        joint_topics = {name: section.joints for name, section in sections.items()}
    except ValueError as exc:
        raise InputFileError(path, None, str(exc)) from None
    arm, jaw = select_topics(path, joint_topics, {name: "sensor_msgs/JointState (CSV)" for name in sections},
                             options.topic, options.jaw_topic)
    streams: list[JointStream | None] = []
    notes: list[str] = []
    integral = [sections[n].stamps for n in (arm, jaw) if n is not None and sections[n].stamps.dtype.kind == "i"]
    origin = min(int(s[0]) for s in integral) if integral else 0  # integers first: a double of 1.7e18 ns loses them
    for name in (arm, jaw):
        if name is None:
            streams.append(None)
            continue
        section = sections[name]
        check_joint_values(path, section.fields, section.joints, section.lines, "line", f"topic {name}")
        unit, note = detect_time_unit(section.stamps, path, f"{name}'s {section.time_column}",
                                      options.time_unit)
        if note and options.time_unit is None and unit != "ns":
            notes.append(note)
        stamps = (section.stamps - origin if section.stamps.dtype.kind == "i" else section.stamps).astype(float)
        streams.append(JointStream(topic=name, stamps=stamps * TIME_UNITS[unit], joints=section.joints,
                                   position=section.fields["position"], velocity=section.fields.get("velocity"),
                                   effort=section.fields.get("effort")))
    assert streams[0] is not None
    log = merge(streams[0], streams[1], path, "dvrk-csv")
    log.notes = notes + log.notes
    return log
