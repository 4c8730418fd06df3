"""Test bags written with rosbags' own writers (ROS 1, ROS 2 sqlite3 and mcap) from joint arrays.

A slice of the shared 2018 log (a few seconds) becomes the dVRK 2.x topics ``/PSM1/measured_js``
(yaw .. wrist_yaw) and ``/PSM1/jaw/measured_js`` (jaw), or the dVRK 1.x ones
``/dvrk/PSM1/state_joint_current`` (``outer_yaw`` ...) and ``/dvrk/PSM1/state_jaw_current``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

_REPO = Path(__file__).resolve().parents[2]
#: <repo>/../shared/reference/dvrk_logs/wpi_psm_excitation1_2018.csv (no license: read, never copied);
#: a git worktree under <project>/wt/ finds it two levels up.
LOG_2018 = next((p for p in (_REPO / ".." / "shared", _REPO / ".." / ".." / "shared")
                 if (p / "reference").is_dir()), _REPO / ".." / "shared") / "reference" / "dvrk_logs" / \
    "wpi_psm_excitation1_2018.csv"
JOINTS = ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw")
#: 2018-ish epoch [ns]: real stamps are large integers.
EPOCH_NS = 1_530_000_000_123_456_789
FORMATS = ("ros1", "sqlite3", "mcap")
TOPICS = {
    2: ("/PSM1/measured_js", "/PSM1/jaw/measured_js", list(JOINTS[:6]), ["jaw"]),
    1: ("/dvrk/PSM1/state_joint_current", "/dvrk/PSM1/state_jaw_current",
        [f"outer_{j}" for j in JOINTS[:6]], ["outer_wrist_open_angle"]),
}


def rosbags_or_skip():
    """Skip, naming the extra, when rosbags is not installed."""
    return pytest.importorskip("rosbags", reason="needs the 'bags' extra: pip install 'psm-model[bags]'")


def log_slice(seconds: float = 4.0) -> dict[str, np.ndarray]:
    """The first ``seconds`` of the shared 2018 log: t, q, velocity, effort (N, 7)."""
    if not LOG_2018.is_file():
        pytest.skip(f"the dVRK logs are not available: {LOG_2018} (needs ../shared/reference beside the repo)")
    rows = int(seconds * 200) + 1
    data = np.loadtxt(LOG_2018, delimiter=",", skiprows=1, max_rows=rows)
    return {"t": data[:, 0], "q": data[:, 1:8], "velocity": data[:, 8:15], "effort": data[:, 15:22]}


def _message(typestore, stamp_ns: int, names, position, velocity, effort):
    types = typestore.types
    header_type, time_type = types["std_msgs/msg/Header"], types["builtin_interfaces/msg/Time"]
    extra = {"seq": 0} if "seq" in header_type.__dataclass_fields__ else {}
    header = header_type(stamp=time_type(sec=stamp_ns // 10 ** 9, nanosec=stamp_ns % 10 ** 9), frame_id="", **extra)
    return types["sensor_msgs/msg/JointState"](header=header, name=list(names), position=np.asarray(position, float),
                                               velocity=np.asarray(velocity, float), effort=np.asarray(effort, float))


def write_bag(path: Path, fmt: str, stamps_ns, q, velocity, effort, dvrk: int = 2, jaw_stamps_ns=None,
              extra_topics: bool = True, joint_state: bool = True, arm: str = "PSM1") -> Path:
    """Write the joints as a bag; returns the path to give the commands (a file or a folder).

    Args:
        fmt: ``"ros1"`` (``path.bag``), ``"sqlite3"`` or ``"mcap"`` (a ROS 2 bag folder ``path``).
        stamps_ns: the arm messages' header stamps [ns] (received 1 ms later).
        jaw_stamps_ns: the jaw messages' stamps (default: the arm's); the jaw is q[:, 6] there.
        extra_topics: also write a std_msgs/String topic (a bag holds more than joints).
        joint_state: False writes the joints as Float64MultiArray (a bag without JointState).
        arm: the arm's name in the topics (``PSM1``, ``PSM2`` ...).
    """
    rosbags_or_skip()
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin
    from rosbags.rosbag2 import Writer as Writer2
    from rosbags.typesys import Stores, get_typestore

    arm_topic, jaw_topic, arm_names, jaw_names = TOPICS[dvrk]
    arm_topic, jaw_topic = arm_topic.replace("PSM1", arm), jaw_topic.replace("PSM1", arm)
    ros1 = fmt == "ros1"
    typestore = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    serialize = typestore.serialize_ros1 if ros1 else typestore.serialize_cdr
    target = path.with_suffix(".bag") if ros1 else path
    writer = Writer1(target) if ros1 else Writer2(target, version=9, storage_plugin=(
        StoragePlugin.SQLITE3 if fmt == "sqlite3" else StoragePlugin.MCAP))
    jaw_stamps_ns = stamps_ns if jaw_stamps_ns is None else jaw_stamps_ns
    kind = "sensor_msgs/msg/JointState" if joint_state else "std_msgs/msg/Float64MultiArray"
    with writer:
        arm = writer.add_connection(arm_topic, kind, typestore=typestore)
        jaw = writer.add_connection(jaw_topic, kind, typestore=typestore)
        other = writer.add_connection("/rosout_agg", "std_msgs/msg/String", typestore=typestore) if extra_topics \
            else None
        for k, stamp in enumerate(stamps_ns):
            if joint_state:
                message = _message(typestore, int(stamp), arm_names, q[k, :6], velocity[k, :6], effort[k, :6])
            else:
                message = typestore.types["std_msgs/msg/Float64MultiArray"](
                    layout=typestore.types["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0), data=q[k])
            writer.write(arm, int(stamp) + 1_000_000, serialize(message, kind))
        for k, stamp in enumerate(jaw_stamps_ns):
            if joint_state:
                message = _message(typestore, int(stamp), jaw_names, q[k, 6:], velocity[k, 6:], effort[k, 6:])
                writer.write(jaw, int(stamp) + 1_000_000, serialize(message, kind))
        if other is not None:
            text = typestore.types["std_msgs/msg/String"](data="hello")
            writer.write(other, int(stamps_ns[0]), serialize(text, "std_msgs/msg/String"))
    return target
