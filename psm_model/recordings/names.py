"""Joint and topic names as the dVRK writes them, mapped to psm-model's joint names.

A recording names its joints the way its controller does: dVRK 2.x ``measured_js`` uses
``yaw, pitch, insertion, roll, wrist_pitch, wrist_yaw`` (and ``jaw`` on ``jaw/measured_js``),
dVRK 1.x and the URDFs ``outer_yaw, outer_pitch, outer_insertion, outer_roll,
outer_wrist_pitch, outer_wrist_yaw, outer_wrist_open_angle``, and ROS tools often put the arm
in front (``PSM1_outer_yaw``, ``PSM1/yaw``, ``one_outer_yaw_joint``). :func:`canonical_joint`
strips those prefixes and suffixes (case-insensitive) and returns one of
:data:`psm_model.constants.PSM_JOINTS`, or None for a name that is not a PSM joint. The table
of accepted names is in docs/identification.md.
"""

from __future__ import annotations

import re

from psm_model.constants import ARM_JOINTS, PSM_JOINTS

#: Other spellings of a joint (after the prefixes and suffixes are stripped).
ALIASES = {
    "open_angle": "jaw",
    "wrist_open_angle": "jaw",
    "jaw_angle": "jaw",
    "gripper": "jaw",
}
#: An arm prefix: ``PSM1_``, ``/PSM2/``, ``psm3:``, dVRK 1.x's ``one_`` (its URDF joints).
_ARM_PREFIX = re.compile(r"^/?(?:psm[0-9]*[_/:.]|one_)", re.IGNORECASE)
_OUTER = re.compile(r"^outer_", re.IGNORECASE)
_JOINT_SUFFIX = re.compile(r"_joint$", re.IGNORECASE)

#: The topic names of the arm's measured joint state, newest first: dVRK 2.x, then 1.x.
ARM_TOPIC_SUFFIXES = ("/measured_js", "/state_joint_current")
#: The jaw's measured joint state beside an arm topic (same order as ARM_TOPIC_SUFFIXES).
JAW_TOPIC_SUFFIXES = ("/jaw/measured_js", "/state_jaw_current")


def canonical_joint(name: str) -> str | None:
    """The psm-model joint a recorded joint name stands for, or None.

    >>> canonical_joint("PSM1_outer_wrist_pitch"), canonical_joint("outer_wrist_open_angle")
    ('wrist_pitch', 'jaw')
    """
    text = name.strip()
    for _ in range(2):  # "/PSM1/one_outer_yaw_joint": two prefixes
        text = _ARM_PREFIX.sub("", text)
    text = _JOINT_SUFFIX.sub("", _OUTER.sub("", text)).lower()
    text = ALIASES.get(text, text)
    return text if text in PSM_JOINTS else None


def canonical_joints(names) -> list[str | None]:
    """:func:`canonical_joint` of each name; a joint named twice keeps only its first column.

    Raises:
        ValueError: two names that stand for the same joint (naming both).
    """
    mapped: list[str | None] = []
    seen: dict[str, str] = {}
    for name in names:
        joint = canonical_joint(name)
        if joint is not None and joint in seen:
            raise ValueError(f"{name!r} and {seen[joint]!r} both name the joint {joint!r}")
        if joint is not None:
            seen[joint] = name
        mapped.append(joint)
    return mapped


def is_arm(joints) -> bool:
    """Whether mapped names hold every arm joint (yaw .. wrist_yaw)."""
    present = set(j for j in joints if j is not None)
    return all(j in present for j in ARM_JOINTS)


def is_jaw_only(joints) -> bool:
    """Whether mapped names hold the jaw and no arm joint."""
    present = set(j for j in joints if j is not None)
    return present == {"jaw"}


def arm_prefix(topic: str) -> str | None:
    """The arm part of an arm topic (``/PSM1`` of ``/PSM1/measured_js``), or None."""
    for suffix in ARM_TOPIC_SUFFIXES:
        if topic.endswith(suffix) and not topic.endswith(JAW_TOPIC_SUFFIXES[0]):
            return topic[: -len(suffix)]
    return None


def jaw_topics_for(arm_topic: str) -> list[str]:
    """The jaw topics that go with an arm topic, likeliest first."""
    prefix = arm_prefix(arm_topic)
    if prefix is None:
        return []
    return [prefix + suffix for suffix in JAW_TOPIC_SUFFIXES]
