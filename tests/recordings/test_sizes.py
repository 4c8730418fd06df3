"""Real recording sizes: the bounds admit a 1-hour 1 kHz log of every column, a 600,000-row CSV
is read, and an endless input is still refused at the byte limit (which --max-bytes sets)."""

from __future__ import annotations

import numpy as np

from psm_model import _files
from psm_model import io as psm_io
from psm_model.cli.log import main as psm_log
from psm_model.io import format_rows, read_joint_trajectory
from recordings.bag_writer import log_slice
from recordings.log_files import HEADER

def test_the_bounds_admit_a_one_hour_1khz_recording_of_every_column():
    data = log_slice(1.0)
    rows = np.column_stack([data["t"], data["q"], data["velocity"], data["effort"]])
    text = format_rows(HEADER, rows)  # the log's own numbers, as psm-log writes them
    per_row = (len(text) - len(text.splitlines()[0]) - 1) / len(rows)
    samples = 3600 * 1000
    assert psm_io.MAX_ROWS >= samples
    assert _files.MAX_INPUT_BYTES >= per_row * samples * 1.2, (per_row * samples, _files.MAX_INPUT_BYTES)


def test_a_600000_row_csv_is_read(tmp_path):
    n = 600_000  # a 10-minute 1 kHz recording (the wide columns are timed by scripts/bench.py)
    path = tmp_path / "long.csv"
    rows = "\n".join(map("{:.3f},0.25,-0.5,0.12,1,0,0".format, np.arange(n) / 1000))
    path.write_text("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw\n" + rows + "\n")
    trajectory = read_joint_trajectory(path)
    assert len(trajectory.t) == n and trajectory.lines[-1] == n + 1
    assert np.array_equal(trajectory.t, np.round(np.arange(n) / 1000, 3))  # each the double nearest its text
    assert np.array_equal(trajectory.q[-1], [0.25, -0.5, 0.12, 1, 0, 0, 0])


def test_max_bytes_bounds_a_recording(tmp_path, capsys):
    data = log_slice(1.0)
    path = tmp_path / "j.csv"
    path.write_text(format_rows(HEADER, np.column_stack([data["t"], data["q"], data["velocity"], data["effort"]])))
    size = path.stat().st_size
    assert psm_log([str(path), "-o", str(tmp_path / "o.csv"), "--max-bytes", str(size - 1)]) == 2
    err = capsys.readouterr().err
    assert err == f"psm-log: error: {path}: {size:,} bytes, larger than {size - 1:,}, the limit for a CSV file\n", err
    assert psm_log([str(path), "-o", str(tmp_path / "o.csv"), "--max-bytes", str(size)]) == 0
