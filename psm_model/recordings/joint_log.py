"""The one joint-log type every container is read into: the seven joints on their own stamps.

Whatever the container (a ROS 1 bag, a ROS 2 bag, a dVRK CSV export, psm-model's CSV), a
reader returns a :class:`RecordedJoints`: times in seconds (absolute stamps or the CSV's own
``t``), positions in :data:`psm_model.constants.PSM_JOINTS` order [rad; insertion m], and,
where recorded, velocities [rad/s; m/s] and efforts [N m; insertion N], all in the dVRK's
joint space. The samples are sorted and strictly increasing in time but not yet uniform:
:mod:`psm_model.recordings.resample` puts them on a uniform grid.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from psm_model.constants import PSM_JOINTS


@dataclass
class RecordedJoints:
    """Joint samples of one recording.

    Attributes:
        t: sample times [s], (N,), strictly increasing.
        q: positions, (N, 7) in PSM_JOINTS order (the jaw 0 when not recorded).
        velocity: (N, 7) recorded velocities, or None.
        effort: (N, 7) recorded efforts, or None.
        has_jaw: whether the jaw was recorded.
        path: the file or folder read.
        kind: the container: ``"csv"`` (psm-model's), ``"dvrk-csv"``, ``"ros1"``, ``"ros2"``.
        source: what was read, for messages (e.g. ``"/PSM1/measured_js + /PSM1/jaw/measured_js"``).
        lines: the 1-based file line of each sample (a CSV's), or None.
        notes: statements about the reading (the time unit found, samples merged ...).
        acceleration: (N, 7) given accelerations (psm-model's CSV only), or None.
    """

    t: np.ndarray
    q: np.ndarray
    velocity: np.ndarray | None
    effort: np.ndarray | None
    has_jaw: bool
    path: Path
    kind: str
    source: str = ""
    lines: np.ndarray | None = None
    notes: list[str] = field(default_factory=list)
    acceleration: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.t)

    def take(self, index) -> "RecordedJoints":
        """The samples at ``index`` (a slice, mask or index array) as a new log."""
        def pick(values):
            return None if values is None else values[index]

        return replace(self, t=self.t[index], q=self.q[index], velocity=pick(self.velocity),
                       effort=pick(self.effort), lines=pick(self.lines), acceleration=pick(self.acceleration),
                       notes=list(self.notes))

    def channels(self) -> list[tuple[str, np.ndarray]]:
        """``(name, (N, 7) array)`` of every recorded quantity: position, velocity, effort, acceleration."""
        found = [("position", self.q)]
        for name in ("velocity", "effort", "acceleration"):
            value = getattr(self, name)
            if value is not None:
                found.append((name, value))
        return found


def sort_samples(t: np.ndarray, columns: list[np.ndarray]) -> tuple[np.ndarray, list[np.ndarray], int]:
    """Samples sorted by time with repeated stamps dropped (the first kept).

    Returns:
        ``(t, columns, dropped)``: sorted times, the columns in the same order, and how many
        samples repeated an earlier stamp.
    """
    order = np.argsort(t, kind="stable")
    t = t[order]
    keep = np.ones(len(t), dtype=bool)
    keep[1:] = np.diff(t) > 0
    return t[keep], [c[order][keep] for c in columns], int((~keep).sum())


def joint_matrix(count: int, joints, values: np.ndarray) -> np.ndarray:
    """An (N, 7) PSM_JOINTS array from columns named ``joints`` (None columns skipped, others 0)."""
    out = np.zeros((count, len(PSM_JOINTS)))
    for column, joint in enumerate(joints):
        if joint is not None and column < values.shape[1]:
            out[:, PSM_JOINTS.index(joint)] = values[:, column]
    return out
