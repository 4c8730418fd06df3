"""A bag's own counts and lengths held against its size, before anything is allocated from them.

A bag says how long its records are (a ROS 1 bag's length fields) and how many messages it
holds (the index counts; a ROS 2 bag's ``metadata.yaml``). A corrupt or hand-edited bag can say
anything: a length of 4 GiB in a 500 kB file, 99,999,999 messages in 540 kB. Read as they are,
such numbers become allocations that run out of memory. :func:`check_ros1_records` walks a
ROS 1 bag's top-level records (``#ROSBAG V2.0``, then per record a uint32 header length, the
header, a uint32 data length and the data) and refuses a length beyond the file's end;
:func:`check_counts` refuses a message count that the bag's bytes cannot hold (every stored
message takes at least :data:`MIN_MESSAGE_BYTES`, its 8-byte time stamp). Both refuse in one
line naming the file, ``corrupt bag: ...``.
"""

from __future__ import annotations

import struct
from pathlib import Path

from psm_model.errors import InputFileError

#: The fewest bytes a stored message of any type takes in any bag format [bytes] (its time stamp).
MIN_MESSAGE_BYTES = 8
#: A ROS 1 bag's first bytes (its first line, less the newline); the containers are told by them
#: (:func:`psm_model.recordings.reader.container`).
ROS1_MAGIC = b"#ROSBAG V2.0"
#: A ROS 1 bag's first line.
ROS1_MAGIC_LINE = ROS1_MAGIC + b"\n"


def corrupt(path, text: str) -> InputFileError:
    """The one-line error of a corrupt bag."""
    return InputFileError(path, None, f"corrupt bag: {text}")


def check_ros1_records(path: Path) -> None:
    """Refuse a ROS 1 bag whose record lengths run beyond its end (see the module docstring).

    Raises:
        InputFileError: ``corrupt bag: the record at byte B gives a header (data) length of L
            bytes, beyond the file's S``.
    """
    size = path.stat().st_size
    with open(path, "rb") as handle:
        if handle.read(len(ROS1_MAGIC_LINE)) != ROS1_MAGIC_LINE:
            return  # not a ROS 1 bag's start: the bag library says what it is
        position = len(ROS1_MAGIC_LINE)
        while position < size:
            start = position
            for part in ("header", "data"):
                handle.seek(position)
                field = handle.read(4)
                if len(field) < 4:
                    raise corrupt(path, f"the record at byte {start:,} ends inside its {part} length "
                                        f"(the file has {size:,} bytes: truncated?)")
                (length,) = struct.unpack("<I", field)
                position += 4 + length
                if position > size:
                    raise corrupt(path, f"the record at byte {start:,} gives a {part} length of {length:,} bytes, "
                                        f"beyond the file's {size:,} (truncated?)")


def check_counts(path, counts: dict[str, int], size: int) -> None:
    """Refuse message counts (topic -> messages) that ``size`` bytes cannot hold.

    Raises:
        InputFileError: ``corrupt bag: its index counts N messages (of TOPIC), more than its S
            bytes can hold``.
    """
    total = sum(counts.values())
    if total * MIN_MESSAGE_BYTES <= size:
        return
    topic = max(counts, key=lambda name: counts[name])
    raise corrupt(path, f"its index counts {total:,} messages ({counts[topic]:,} of {topic}), more than its "
                        f"{size:,} bytes can hold (at least {MIN_MESSAGE_BYTES} bytes a message)")
