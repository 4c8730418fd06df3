"""Choosing the arm's and the jaw's JointState topics, and merging them into one joint log.

Every container gives its JointState topics as :class:`JointStream` (stamps in seconds, the
mapped joint of each column). :func:`select_topics` finds the arm topic (the one whose names
are a PSM's: yaw .. wrist_yaw; a measured one, ``measured_js`` or ``state_joint_current``,
before a setpoint) and its jaw topic (``<arm>/jaw/measured_js`` or ``state_jaw_current``, or
a topic that holds the jaw alone), or takes ``--topic`` / ``--jaw-topic``; the errors list the
topics there are. :func:`merge` interpolates the jaw onto the arm's stamps.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from psm_model.constants import PSM_JOINTS
from psm_model.errors import InputFileError
from psm_model.recordings.joint_log import RecordedJoints, joint_matrix, sort_samples
from psm_model.recordings.names import ARM_TOPIC_SUFFIXES, is_arm, is_jaw_only, jaw_topics_for
from psm_model.recordings.resample import lagrange4


@dataclass
class JointStream:
    """One JointState topic's samples.

    Attributes:
        topic: its name.
        stamps: times [s], (N,), as recorded (sorted by :func:`merge`).
        joints: the mapped joint of each column (None: not a PSM joint).
        position: (N, k); velocity, effort: (N, k) or None (not recorded in every message).
    """

    topic: str
    stamps: np.ndarray
    joints: list[str | None]
    position: np.ndarray
    velocity: np.ndarray | None = None
    effort: np.ndarray | None = None


def _listing(topics: dict[str, str]) -> str:
    shown = [f"{name} ({kind})" for name, kind in sorted(topics.items())]
    more = f" and {len(shown) - 12} more" if len(shown) > 12 else ""
    return ", ".join(shown[:12]) + more if shown else "none"


def select_topics(where, joint_topics: dict[str, list[str | None]], all_topics: dict[str, str],
                  topic: str | None = None, jaw_topic: str | None = None) -> tuple[str, str | None]:
    """The arm topic and its jaw topic (None when the arm topic has the jaw, or there is none).

    Args:
        where: the recording, for messages.
        joint_topics: JointState topic -> the mapped joints of its first message.
        all_topics: every topic -> its message type (listed in the errors).
        topic, jaw_topic: the user's choice (``--topic``, ``--jaw-topic``), or None.

    Raises:
        InputFileError: a chosen topic that is not there or not a PSM's JointState, no arm
            topic, or several (the message lists the topics).
    """
    if topic is not None:
        if topic not in joint_topics:
            what = "is not in the recording" if topic not in all_topics else f"is a {all_topics[topic]}, not a JointState"
            raise InputFileError(where, None, f"--topic {topic} {what}; topics: {_listing(all_topics)}")
        if not is_arm(joint_topics[topic]):
            raise InputFileError(where, None, f"--topic {topic}: its joints {joint_topics[topic]} are not a PSM's "
                                 f"(yaw .. wrist_yaw); topics: {_listing(all_topics)}")
        arm = topic
    else:
        arms = [name for name, joints in joint_topics.items() if is_arm(joints)]
        if not arms:
            raise InputFileError(where, None, f"no JointState topic with a PSM's joints (yaw .. wrist_yaw); topics: "
                                 f"{_listing(all_topics)}")
        measured = [name for name in arms if name.endswith(ARM_TOPIC_SUFFIXES)]
        arms = measured or arms
        if len(arms) > 1:
            raise InputFileError(where, None, f"several arm topics: {', '.join(sorted(arms))}; choose one with --topic")
        arm = arms[0]
    if "jaw" in joint_topics[arm]:
        if jaw_topic is not None:
            raise InputFileError(where, None, f"--jaw-topic {jaw_topic}: the arm topic {arm} has the jaw already")
        return arm, None
    if jaw_topic is not None:
        if jaw_topic not in joint_topics or not is_jaw_only(joint_topics[jaw_topic]):
            raise InputFileError(where, None, f"--jaw-topic {jaw_topic} is not a JointState of the jaw alone; topics: "
                                 f"{_listing(all_topics)}")
        return arm, jaw_topic
    for name in jaw_topics_for(arm):
        if name in joint_topics and is_jaw_only(joint_topics[name]):
            return arm, name
    jaws = [name for name, joints in joint_topics.items() if is_jaw_only(joints)]
    return arm, jaws[0] if len(jaws) == 1 else None


def _matrices(stream: JointStream) -> tuple[np.ndarray, list[np.ndarray]]:
    t, columns, _ = sort_samples(stream.stamps, [c for c in (stream.position, stream.velocity, stream.effort)
                                                 if c is not None])
    return t, columns


def merge(arm: JointStream, jaw: JointStream | None, path: Path, kind: str) -> RecordedJoints:
    """The arm's samples with the jaw's interpolated onto the arm's stamps.

    Arm samples outside the jaw's span are dropped (a note says how many). Quantities the jaw
    lacks (velocity, effort) leave the merged log without them.

    Raises:
        InputFileError: a jaw topic with fewer than two messages, or no overlap with the arm.
    """
    t, arm_columns = _matrices(arm)
    repeated = len(arm.stamps) - len(t)
    names = ["position"] + [n for n in ("velocity", "effort") if getattr(arm, n) is not None]
    values = {n: joint_matrix(len(t), arm.joints, c) for n, c in zip(names, arm_columns)}
    notes = [f"{repeated:,} messages of {arm.topic} repeat an earlier stamp: dropped"] if repeated else []
    has_jaw = "jaw" in arm.joints
    source = arm.topic
    if jaw is not None:
        jt, jaw_columns = _matrices(jaw)
        if len(jt) < 2:
            raise InputFileError(path, None, f"the jaw topic {jaw.topic} has {len(jt)} message(s)")
        inside = (t >= jt[0]) & (t <= jt[-1])
        if inside.sum() < 2:
            raise InputFileError(path, None, f"the jaw topic {jaw.topic} does not overlap {arm.topic} in time")
        if not inside.all():
            notes.append(f"{int((~inside).sum()):,} samples of {arm.topic} outside {jaw.topic}'s time span dropped")
        t = t[inside]
        values = {n: v[inside] for n, v in values.items()}
        jaw_names = ["position"] + [n for n in ("velocity", "effort") if getattr(jaw, n) is not None]
        column = jaw.joints.index("jaw")
        jaw_values = dict(zip(jaw_names, jaw_columns))
        for name in list(values):
            if name not in jaw_values:
                del values[name]  # the jaw has no such quantity: leave it out altogether
                notes.append(f"{jaw.topic} has no {name}: the log has none")
                continue
            values[name][:, PSM_JOINTS.index("jaw")] = lagrange4(jt, jaw_values[name][:, column:column + 1], t)[:, 0]
        has_jaw = True
        source = f"{arm.topic} + {jaw.topic}"
    return RecordedJoints(t=t, q=values["position"], velocity=values.get("velocity"), effort=values.get("effort"),
                          has_jaw=has_jaw, path=Path(path), kind=kind, source=source, notes=notes)
