"""What a recording holds, as text lines (``psm-log --info``): topics, types, counts, rates,
jitter and duration, then what the commands would read from it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from psm_model.recordings import bags
from psm_model.recordings.reader import container
from psm_model.recordings.resample import timing

KINDS = {"ros1": "ROS 1 bag", "ros2": "ROS 2 bag", "dvrk-csv": "dVRK CSV export", "csv": "joints CSV"}


def _rate_text(t: np.ndarray | None) -> str:
    if t is None or len(t) < 2:
        return ""
    report = timing(t)
    return (f", {report.rate:.5g} Hz, jitter rms {report.jitter_rms * 1e3:.3g} ms, {report.duration:.4g} s"
            + (f", {len(report.gaps)} gap(s)" if report.gaps else ""))


def topic_lines(path, max_bytes: int | None = None) -> list[str]:
    """One line per topic of a bag (receive times) or per section of a dVRK CSV export."""
    kind = container(path)
    lines = [f"{path}: {KINDS[kind]}"]
    if kind in ("ros1", "ros2"):
        for topic in bags.summaries(Path(path), max_bytes, receive_times=True):
            lines.append(f"  {topic.name}: {topic.msgtype}, {topic.count:,} messages{_rate_text(topic.receive_times)}")
    elif kind == "dvrk-csv":
        from psm_model.recordings.dvrk_csv import read_dvrk_csv

        for section in read_dvrk_csv(path, max_bytes):
            width = section.fields["position"].shape[1]
            lines.append(f"  {section.name}: {len(section.stamps):,} rows, {width} positions, time column "
                         f"{section.time_column}")
    return lines
