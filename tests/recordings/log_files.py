"""Joint logs written as files for the recording tests: our own CSV, and the dVRK's
data_collection export (two topic sections, nanosecond stamps)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from psm_model.io import write_csv
from recordings.bag_writer import JOINTS, TOPICS

#: Our own CSV's columns: t, the positions, then ``<joint>_vel`` and ``<joint>_effort``.
HEADER = ["t", *JOINTS, *(f"{j}_vel" for j in JOINTS), *(f"{j}_effort" for j in JOINTS)]


def write_log_csv(path: Path, data, t=None, names=None, q=None) -> Path:
    """``data`` (from ``log_slice``) as our own CSV; ``t``, ``q`` and the joint ``names`` replace
    the slice's where given."""
    names = names or JOINTS
    header = ["t", *names, *(f"{j}_vel" for j in names), *(f"{j}_effort" for j in names)]
    t = data["t"] if t is None else t
    q = data["q"] if q is None else q
    return write_csv(path, header, np.column_stack([t, q, data["velocity"], data["effort"]]))


def write_dvrk_export(path: Path, data, names: bool = True) -> Path:
    """A data_collection-style export: two topic sections, timestamp [ns], name.K, position.K ..."""
    arm, jaw, arm_names, jaw_names = TOPICS[2]
    stamps = 1_530_000_000_000_000_000 + np.round(data["t"] * 1e9).astype(np.int64)
    lines = []
    for topic, columns, labels in ((arm, slice(0, 6), arm_names), (jaw, slice(6, 7), jaw_names)):
        width = columns.stop - columns.start
        lines.append(f"# Topic: {topic}")
        cells = ["timestamp"] + ([f"name.{k}" for k in range(width)] if names else [])
        cells += [f"{kind}.{k}" for kind in ("position", "velocity", "effort") for k in range(width)]
        lines.append(",".join(cells))
        for k in range(len(stamps)):
            row = [str(stamps[k])] + (labels if names else [])
            row += ["%.17g" % v for kind in ("q", "velocity", "effort") for v in data[kind][k, columns]]
            lines.append(",".join(row))
    path.write_text("\n".join(lines) + "\n")
    return path
