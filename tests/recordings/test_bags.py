"""ROS bags written with rosbags' own writers from a slice of the shared 2018 log, read back by
psm-log and the commands: every container gives the same CSV, the CSV it came from, the same
efforts and the same identification; broken bags and wrong topics give one line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from helpers import assert_close, one_line

from psm_model.cli.id import main as psm_id
from psm_model.cli.identify import main as psm_identify
from psm_model.cli.log import main as psm_log
from psm_model.identification import check_parameter_set
from psm_model.io import read_table
from psm_model.cli._recording_options import RecordingOptions, load_logs
from recordings.bag_writer import EPOCH_NS, FORMATS, JOINTS, log_slice, rosbags_or_skip, write_bag
from recordings.log_files import HEADER, write_log_csv

@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """The 2018 slice as a CSV (t from 0, 200 Hz) and as a bag of each format."""
    rosbags_or_skip()
    folder = tmp_path_factory.mktemp("bags")
    data = log_slice(4.0)
    csv = write_log_csv(folder / "slice.csv", data)
    stamps = EPOCH_NS + np.round(data["t"] * 1e9).astype(np.int64)
    bags = {fmt: write_bag(folder / f"slice_{fmt}", fmt, stamps, data["q"], data["velocity"], data["effort"])
            for fmt in FORMATS}
    return folder, data, csv, bags


def _table(path: Path) -> np.ndarray:
    table = read_table(path, ("t",), allow_extra=True)
    assert table.header == HEADER, table.header
    return table.stack(HEADER)


def test_every_container_round_trips_to_the_csv_it_came_from(recording, capsys):
    folder, data, csv, bags = recording
    expected = np.column_stack([data["t"], data["q"], data["velocity"], data["effort"]])
    outputs = {}
    for fmt, bag in bags.items():
        out = folder / f"from_{fmt}.csv"
        assert psm_log([str(bag), "-o", str(out)]) == 0, capsys.readouterr().err
        outputs[fmt] = _table(out)
        assert_close(outputs[fmt], expected, atol=1e-9, what=f"{fmt} bag -> CSV against the source CSV")
    for fmt in FORMATS[1:]:
        assert_close(outputs[fmt], outputs[FORMATS[0]], atol=1e-12, what=f"{fmt} against ros1")
    out = capsys.readouterr().out
    assert "/PSM1/measured_js + /PSM1/jaw/measured_js" in out and "801 samples over 4 s at 200 Hz" in out


def test_psm_id_on_a_bag_equals_psm_id_on_the_csv(recording, capsys):
    folder, _, csv, bags = recording
    assert psm_id([str(bags["mcap"]), "-o", str(folder / "tau_bag.csv")]) == 0, capsys.readouterr().err
    assert psm_id([str(csv), "-o", str(folder / "tau_csv.csv")]) == 0, capsys.readouterr().err
    bag = read_table(folder / "tau_bag.csv", ("t",), allow_extra=True)
    plain = read_table(folder / "tau_csv.csv", ("t",), allow_extra=True)
    assert bag.header == plain.header == ["t", *JOINTS]
    assert_close(bag.stack(bag.header), plain.stack(plain.header), atol=1e-9, rtol=1e-9, what="efforts bag vs CSV")


def test_dvrk_1x_topics_and_names_read_the_same(recording, tmp_path, capsys):
    _, data, _, bags = recording
    stamps = EPOCH_NS + np.round(data["t"] * 1e9).astype(np.int64)
    old = write_bag(tmp_path / "old", "ros1", stamps, data["q"], data["velocity"], data["effort"], dvrk=1)
    assert psm_log([str(old), "-o", str(tmp_path / "old.csv")]) == 0, capsys.readouterr().err
    assert psm_log([str(bags["ros1"]), "-o", str(tmp_path / "new.csv")]) == 0
    assert "/dvrk/PSM1/state_joint_current + /dvrk/PSM1/state_jaw_current" in capsys.readouterr().out
    assert_close(_table(tmp_path / "old.csv"), _table(tmp_path / "new.csv"), atol=1e-12, what="1.x vs 2.x")


def _jittered(data, rng, jitter=0.2, drop=0.01):
    """Stamps moved by up to +-jitter of the step with ``drop`` of the messages left out; the
    positions, velocities and efforts are the log's own, interpolated to the moved stamps by a
    cubic spline (a signal sampled at irregular times)."""
    from scipy.interpolate import CubicSpline

    t = data["t"]
    step = t[1] - t[0]
    moved = t + rng.uniform(-jitter, jitter, len(t)) * step
    moved[0], moved[-1] = t[0], t[-1]
    keep = np.ones(len(t), dtype=bool)
    keep[rng.choice(np.arange(5, len(t) - 5), int(drop * len(t)), replace=False)] = False
    moved = moved[keep]
    values = {name: CubicSpline(t, data[name])(moved) for name in ("q", "velocity", "effort")}
    return moved, values


def test_jittered_stamps_with_drops_give_the_same_efforts_and_metric(recording, tmp_path, rng, capsys):
    folder, data, csv, bags = recording
    moved, values = _jittered(data, rng)
    stamps = EPOCH_NS + np.round(moved * 1e9).astype(np.int64)
    bag = write_bag(tmp_path / "jitter", "mcap", stamps, values["q"], values["velocity"], values["effort"])
    assert psm_log([str(bag), "-o", str(tmp_path / "j.csv")]) == 0
    out = capsys.readouterr().out
    assert "8 dropped" in out, out  # 1 % of 801, by construction
    resampled = _table(tmp_path / "j.csv")
    n = len(resampled)
    assert n in (800, 801), n  # the rate is estimated from the moved stamps: the last point may fall off
    # the grid is 200 Hz again (the rate fitted to the stamps: error about 0.115 jitter sqrt(12) / N^1.5 steps)
    assert_close(resampled[:, 0], data["t"][:n], atol=1e-4, what="the resampled grid [s]")
    # positions back at the original samples within the interpolation error of a measured (not
    # smooth: encoder steps, noise) signal moved twice, 1.2e-3 rad at worst on this slice
    assert_close(resampled[:, 1:8], data["q"][:n], atol=2e-3, what="positions after resampling [rad, m]")
    assert np.sqrt(np.mean((resampled[:, 1:8] - data["q"][:n]) ** 2)) < 2e-4
    clean, = load_logs(bags["mcap"], RecordingOptions())
    shaken, = load_logs(bag, RecordingOptions())
    a = check_parameter_set("wpi2018", clean)
    b = check_parameter_set("wpi2018", shaken)
    # the identification metric moves by at most 0.005 (it moved by 6e-4 when this was written)
    assert_close(b.table.relative, a.table.relative, atol=0.005, what="metric relative error, jittered vs clean")
    # the set predicts the same efforts on the metric's processed samples: within 0.5 % rms per
    # joint (1.2e-3 at worst when this was written); the grid may be one sample shorter
    n = min(len(a.predicted), len(b.predicted))
    scale = np.sqrt(np.mean(a.predicted[:n] ** 2, axis=0))
    change = np.sqrt(np.mean((b.predicted[:n] - a.predicted[:n]) ** 2, axis=0))
    assert np.all(change <= 5e-3 * scale), f"rms prediction change {change / scale} of the rms prediction"


def test_the_same_parameter_set_from_a_bag_and_from_its_csv(recording, tmp_path, capsys):
    _, _, csv, bags = recording
    common = ["--unconstrained", "--smoothing", "default", "--name", "same"]
    code_bag = psm_identify(["fit", str(bags["sqlite3"]), "-o", str(tmp_path / "bag.yaml"), *common])
    code_csv = psm_identify(["fit", str(csv), "-o", str(tmp_path / "csv.yaml"), *common])
    out = capsys.readouterr().out
    assert code_bag == code_csv, out
    if code_csv == 0:
        bag = (tmp_path / "bag.yaml").read_text().replace(str(bags["sqlite3"].name), "LOG")
        plain = (tmp_path / "csv.yaml").read_text().replace(csv.name, "LOG")
        assert bag == plain
    train = [line for line in out.splitlines() if line.startswith("train ")]
    assert len(train) == 2 and train[0].split(" ", 2)[2] == train[1].split(" ", 2)[2], train


# --------------------------------------------------------------------------- one clear line
def test_a_truncated_or_corrupt_bag_isone_line(recording, tmp_path, capsys):
    _, _, _, bags = recording
    source = bags["ros1"].read_bytes()
    cases = {"truncated.bag": source[: len(source) // 2], "corrupt.bag": source[:4000] + bytes(range(256)) * 50,
             "empty.bag": b"", "text.mcap": b"t,yaw\n0,0\n"}
    mcap = next(bags["mcap"].glob("*.mcap")).read_bytes()
    cases["cut.mcap"] = mcap[: len(mcap) // 3]
    for name, payload in cases.items():
        path = tmp_path / name
        path.write_bytes(payload)
        out = tmp_path / "out.csv"
        assert psm_log([str(path), "-o", str(out)]) == 2, name
        line = one_line(capsys.readouterr().err)
        assert line.startswith(f"psm-log: error: {path}: "), line
        assert not out.exists()


def test_a_bag_without_joint_states_lists_its_topics(recording, tmp_path, capsys):
    _, data, _, _ = recording
    stamps = EPOCH_NS + np.round(data["t"] * 1e9).astype(np.int64)
    bag = write_bag(tmp_path / "arrays", "mcap", stamps, data["q"], data["velocity"], data["effort"], joint_state=False)
    assert psm_log([str(bag), "-o", str(tmp_path / "o.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert "no JointState topic with a PSM's joints" in line and "/PSM1/measured_js (std_msgs/msg/Float64MultiArray)" \
        in line and "/rosout_agg (std_msgs/msg/String)" in line, line


def test_a_wrong_topic_lists_the_topics(recording, tmp_path, capsys):
    _, _, _, bags = recording
    assert psm_log([str(bags["ros1"]), "-o", str(tmp_path / "o.csv"), "--topic", "/PSM2/measured_js"]) == 2
    line = one_line(capsys.readouterr().err)
    assert "--topic /PSM2/measured_js is not in the recording; topics: /PSM1/jaw/measured_js" in line, line
    assert psm_log([str(bags["ros1"]), "--info", "--topic", "/rosout_agg"]) == 2
    assert "--topic /rosout_agg is a std_msgs/msg/String, not a JointState" in one_line(capsys.readouterr().err)
    assert not (tmp_path / "o.csv").exists()


def test_without_rosbags_a_bag_names_the_extra(recording, tmp_path):
    _, _, _, bags = recording
    code = ("import sys; sys.modules['rosbags'] = None\n"  # rosbags absent: its import fails
            "from psm_model.cli.log import main\n"
            f"sys.exit(main([{str(bags['ros1'])!r}, '-o', {str(tmp_path / 'o.csv')!r}]))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert done.returncode == 2
    assert done.stderr == (f"psm-log: error: {bags['ros1']}: reading ROS bags needs the rosbags package: "
                           "pip install 'psm-model[bags]'\n"), done.stderr


def test_a_jaw_on_its_own_stamps_is_merged_onto_the_arms(recording, tmp_path, capsys):
    """The jaw published at 100 Hz, 2.5 ms after the arm's samples (values: a cubic spline of the
    log's jaw at those times): merged onto the arm's stamps it is the log's jaw again."""
    from scipy.interpolate import CubicSpline

    _, data, _, _ = recording
    t = data["t"]
    jaw_t = np.arange(0.0025, t[-1], 0.01)
    arm_stamps = EPOCH_NS + np.round(t * 1e9).astype(np.int64)
    jaw_stamps = EPOCH_NS + np.round(jaw_t * 1e9).astype(np.int64)
    rows = {name: data[name].copy() for name in ("q", "velocity", "effort")}
    for name in rows:  # write_bag takes jaw message k from row k's column 6
        rows[name][: len(jaw_t), 6] = CubicSpline(t, data[name][:, 6])(jaw_t)
    bag = write_bag(tmp_path / "jaw", "ros1", arm_stamps, rows["q"], rows["velocity"], rows["effort"],
                    jaw_stamps_ns=jaw_stamps)
    assert psm_log([str(bag), "-o", str(tmp_path / "j.csv")]) == 0, capsys.readouterr().err
    merged = _table(tmp_path / "j.csv")
    inside = (t >= jaw_t[0]) & (t <= jaw_t[-1])  # arm samples outside the jaw's span are dropped
    assert len(merged) == inside.sum()
    assert_close(merged[:, 1:7], data["q"][inside, :6], atol=1e-12, what="the arm's joints, as recorded")
    assert_close(merged[:, 7], data["q"][inside, 6], atol=2e-3, what="the jaw on the arm's stamps [rad]")
