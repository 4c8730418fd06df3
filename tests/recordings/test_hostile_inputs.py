"""Hostile recordings: values no PSM gives, bags whose own numbers lie, rates that make no grid,
stale segment files, millisecond stamps under ``t``; through the real readers and commands."""

from __future__ import annotations

import os
import resource
import subprocess
import sys

import numpy as np
import pytest
from helpers import assert_close, one_line

from psm_model.cli.id import main as psm_id
from psm_model.cli.identify import main as psm_identify
from psm_model.cli.log import main as psm_log
from psm_model.cli.wrench import main as psm_wrench
from psm_model.errors import InputFileError
from psm_model.identification.logs import JointLog, check_log, read_log
from psm_model.io import MAX_ROWS, read_table
from psm_model.recordings.bounds import BOUNDS, first_out_of_bounds
from recordings.bag_writer import EPOCH_NS, FORMATS, JOINTS, log_slice, rosbags_or_skip, write_bag
from recordings.log_files import write_dvrk_export, write_log_csv

KINDS = {"position": "q", "velocity": "velocity", "effort": "effort"}


@pytest.fixture(scope="module")
def data():
    return log_slice(4.0)


def _spoiled(data, rng, quantity: str, value: float):
    """A copy of the data with one random entry of ``quantity`` set to ``value``: (copy, row, joint)."""
    spoiled = {k: v.copy() for k, v in data.items()}
    row, joint = int(rng.integers(10, len(data["t"]) - 10)), int(rng.integers(0, 7))
    spoiled[KINDS[quantity]][row, joint] = value
    return spoiled, row, joint


# --- the bound itself, against a loop written from its statement --------------------------------


def _first_bad_by_loop(values, bound):
    for row in range(values.shape[0]):
        for column in range(values.shape[1]):
            v = values[row, column]
            if not (np.isfinite(v) and abs(v) <= bound):
                return row, column
    return None


def test_first_out_of_bounds_equals_a_plain_loop(rng):
    for _ in range(200):
        values = rng.normal(scale=3.0, size=(int(rng.integers(1, 30)), 7))
        for _ in range(int(rng.integers(0, 3))):
            values[rng.integers(len(values)), rng.integers(7)] = rng.choice([np.nan, np.inf, -np.inf, 1e300, -11.0])
        assert first_out_of_bounds(values, 10.0) == _first_bad_by_loop(values, 10.0)
    assert first_out_of_bounds(np.array([[10.0, -10.0]]), 10.0) is None  # the bound itself is inside


# --- every reader refuses, naming the file, the sample and the joint -----------------------------


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.parametrize("quantity, value", [("position", np.nan), ("velocity", 1e300), ("effort", -np.inf)])
def test_a_bag_with_a_value_no_psm_gives_isone_line(data, tmp_path, rng, capsys, fmt, quantity, value):
    rosbags_or_skip()
    spoiled, row, joint = _spoiled(data, rng, quantity, value)
    stamps = EPOCH_NS + np.round(data["t"] * 1e9).astype(np.int64)
    bag = write_bag(tmp_path / "bad", fmt, stamps, spoiled["q"], spoiled["velocity"], spoiled["effort"])
    out = tmp_path / "o.csv"
    assert psm_log([str(bag), "-o", str(out)]) == 2
    line = one_line(capsys.readouterr().err)
    topic = "/PSM1/jaw/measured_js" if joint == 6 else "/PSM1/measured_js"
    assert line.startswith(f"psm-log: error: {bag}: {topic}: message {row}: the {quantity} of {JOINTS[joint]} is "), line
    assert not out.exists()


@pytest.mark.parametrize("quantity, value", [("position", 1e300), ("velocity", -2e4), ("effort", 3e4)])
def test_every_command_refuses_a_csv_value_no_psm_gives_naming_its_line(data, tmp_path, rng, capsys, quantity, value):
    spoiled, row, joint = _spoiled(data, rng, quantity, value)
    path = write_log_csv(tmp_path / "bad.csv", spoiled)
    line_number = row + 2  # the header is line 1
    commands = [(psm_log, [str(path), "-o", str(tmp_path / "o.csv")]),
                (psm_identify, ["fit", str(path), "-o", str(tmp_path / "o.yaml")]),
                (psm_wrench, ["estimate", str(path), "-o", str(tmp_path / "w.csv")]),
                (psm_id, [str(path), "-o", str(tmp_path / "tau.csv")])]
    if quantity == "effort":
        commands.pop()  # psm-id computes efforts: it reads none
    for main, argv in commands:
        assert main(argv) == 2, argv
        line = one_line(capsys.readouterr().err)
        assert f"{path}:{line_number}: the {quantity} of {JOINTS[joint]} is {value:.4g}, beyond" in line, line
    assert not [p for p in tmp_path.iterdir() if p.name != "bad.csv"]
    with pytest.raises(InputFileError, match=f"bad.csv:{line_number}: the {quantity} of {JOINTS[joint]}"):
        read_log(path)


def test_a_dvrk_export_with_a_value_no_psm_gives_names_its_line(data, tmp_path, rng, capsys):
    spoiled, row, joint = _spoiled(data, rng, "position", 1e300)
    spoiled["q"][:, 6] = data["q"][:, 6]  # the arm's section: joints 0 .. 5
    joint = min(joint, 5)
    spoiled["q"][row, joint] = 1e300
    export = write_dvrk_export(tmp_path / "export.csv", spoiled)
    assert psm_log([str(export), "-o", str(tmp_path / "o.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    # "# Topic:" on line 1, the header on line 2: data row k on line k + 3
    assert f"{export}:{row + 3}: topic /PSM1/measured_js: the position of {JOINTS[joint]} is 1e+300" in line, line


def test_an_in_memory_log_beyond_the_bound_names_its_sample(data, rng):
    spoiled, row, joint = _spoiled(data, rng, "position", -1e6)
    log = JointLog(t=data["t"], q=spoiled["q"], effort=data["effort"])
    with pytest.raises(InputFileError, match=f"sample {row}: the position of {JOINTS[joint]} is -1e\\+06"):
        check_log(log)


def test_values_at_the_bound_are_read(data, tmp_path, capsys):
    spoiled = {k: v.copy() for k, v in data.items()}
    spoiled["velocity"][5, 3] = BOUNDS["velocity"]
    path = write_log_csv(tmp_path / "edge.csv", spoiled)
    assert psm_log([str(path), "-o", str(tmp_path / "o.csv")]) == 0, capsys.readouterr().err
    table = read_table(tmp_path / "o.csv", ("t",), allow_extra=True)
    assert_close(table.columns["roll_vel"], spoiled["velocity"][:, 3], atol=0, what="velocities as written")


# --- bags whose own lengths and counts lie ------------------------------------------------------


def _capped(argv, limit=2 * 1024 ** 3):
    """psm-log in a process whose address space is capped (an allocation from a lying count fails)."""
    def cap():
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    code = "import sys; from psm_model.cli.log import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=120,
                          preexec_fn=cap, env={**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"})


@pytest.fixture(scope="module")
def good_bags(tmp_path_factory):
    rosbags_or_skip()
    data = log_slice(2.0)
    folder = tmp_path_factory.mktemp("lying")
    stamps = EPOCH_NS + np.round(data["t"] * 1e9).astype(np.int64)
    return {fmt: write_bag(folder / f"good_{fmt}", fmt, stamps, data["q"], data["velocity"], data["effort"])
            for fmt in ("ros1", "sqlite3")}


def test_a_garbled_record_length_is_a_corrupt_bag_inone_line(good_bags, tmp_path):
    payload = bytearray(good_bags["ros1"].read_bytes())
    payload[4096:4200] = b"\xff" * 104
    bag = tmp_path / "garbled.bag"
    bag.write_bytes(bytes(payload))
    for argv in ([str(bag)], [str(bag), "--info"]):
        result = _capped(argv)
        assert result.returncode == 2, result.stderr
        line = one_line(result.stderr)
        assert line.startswith(f"psm-log: error: {bag}: corrupt bag: the record at byte ") and "beyond the file's " \
            f"{len(payload):,}" in line, line


def test_a_message_count_the_bag_cannot_hold_is_a_corrupt_bag(good_bags, tmp_path):
    import shutil

    folder = tmp_path / "lying_metadata"
    shutil.copytree(good_bags["sqlite3"], folder)
    metadata = folder / "metadata.yaml"
    text = metadata.read_text()
    assert "message_count: 401" in text
    metadata.write_text(text.replace("message_count: 401", "message_count: 99999999"))
    size = sum(p.stat().st_size for p in folder.iterdir())
    for argv in ([str(folder), "--info"], [str(folder), "-o", str(tmp_path / "o.csv")]):
        result = _capped(argv)
        assert result.returncode == 2, result.stderr
        line = one_line(result.stderr)
        assert line.startswith(f"psm-log: error: {folder}: corrupt bag: its index counts ") and \
            "99,999,999 of /PSM1/" in line and f"its {size:,} bytes" in line, line
    assert not (tmp_path / "o.csv").exists()


def test_a_bag_longer_than_the_first_buffers_reads_every_message(tmp_path, capsys):
    rosbags_or_skip()
    data = log_slice(25.0)  # 5,001 messages: the buffers (4,096 at first) grow
    stamps = EPOCH_NS + np.round(data["t"] * 1e9).astype(np.int64)
    bag = write_bag(tmp_path / "long", "ros1", stamps, data["q"], data["velocity"], data["effort"])
    assert psm_log([str(bag), "-o", str(tmp_path / "o.csv")]) == 0, capsys.readouterr().err
    table = read_table(tmp_path / "o.csv", ("t",), allow_extra=True)
    assert len(table) == len(data["t"])
    assert_close(table.stack(JOINTS), data["q"], atol=1e-12, what="positions of every message")
    assert_close(table.columns["t"], data["t"] - data["t"][0], atol=1e-9, what="t [s]")


# --- the grid's rate --------------------------------------------------------------------------


def test_a_rate_beyond_any_recording_or_the_row_limit_or_below_two_samples_is_refused(data, tmp_path, capsys):
    path = write_log_csv(tmp_path / "run.csv", data)
    duration = float(data["t"][-1] - data["t"][0])
    out = tmp_path / "o.csv"
    with pytest.raises(SystemExit) as refused:  # the option's own range (the library checks the same bound)
        psm_log([str(path), "-o", str(out), "--rate", "1e9"])
    assert refused.value.code == 2
    assert "argument --rate: must lie in [0.1, 20000] Hz: '1e9'" in one_line(capsys.readouterr().err)
    low = 0.5 / duration
    assert psm_log([str(path), "-o", str(out), "--rate", repr(low)]) == 2
    line = one_line(capsys.readouterr().err)
    assert f"leaves fewer than 2 samples in the recording ({duration:.6g} s long)" in line, line
    assert not out.exists()
    assert psm_log([str(path), "-o", str(out), "--rate", repr(1.001 / duration)]) == 0, capsys.readouterr().err
    assert len(read_table(out, ("t",), allow_extra=True)) == 2
    # a long, sparse recording: 19 kHz over its span would pass the row limit
    sparse = {k: v[::4] for k, v in data.items()}
    t = np.arange(len(sparse["t"])) * 3.0  # 3 s steps, 600 s
    long_path = write_log_csv(tmp_path / "sparse.csv", sparse, t=t)
    rows = int(np.floor(t[-1] * 19000)) + 1
    assert rows > MAX_ROWS
    assert psm_log([str(long_path), "-o", str(tmp_path / "s.csv"), "--rate", "19000"]) == 2
    line = capsys.readouterr().err.splitlines()[-1]
    assert f"19000 Hz over {t[-1]:.6g} s makes {rows:,} rows, more than {MAX_ROWS:,}" in line, line
    assert not (tmp_path / "s.csv").exists()


# --- stale segment files ------------------------------------------------------------------------


def _with_gaps(data, starts):
    """The data with 0.5 s cut out at each start [s] (a pause in the recording)."""
    keep = np.ones(len(data["t"]), dtype=bool)
    for start in starts:
        keep &= ~((data["t"] >= start) & (data["t"] < start + 0.5))
    return {k: v[keep] for k, v in data.items()}


def test_segment_files_of_an_earlier_run_are_named_and_left(data, tmp_path, capsys):
    out = tmp_path / "seg.csv"
    three = write_log_csv(tmp_path / "three.csv", _with_gaps(data, [1.0, 2.5]))
    two = write_log_csv(tmp_path / "two.csv", _with_gaps(data, [1.0]))
    assert psm_log([str(three), "-o", str(out)]) == 0
    assert sorted(p.name for p in tmp_path.glob("seg*")) == ["seg-1.csv", "seg-2.csv", "seg-3.csv"]
    capsys.readouterr()
    assert psm_log([str(two), "-o", str(out)]) == 0
    warnings = [w for w in capsys.readouterr().err.splitlines() if "named like this run's segments" in w]
    assert len(warnings) == 1 and f"not written by it: {tmp_path / 'seg-3.csv'} (" in warnings[0], warnings
    assert (tmp_path / "seg-3.csv").exists()  # a user's file: never deleted
    assert psm_log([str(two), "-o", str(out)]) == 0  # again: the same stale file, named again
    assert "seg-3.csv" in capsys.readouterr().err
    assert psm_log([str(three), "-o", str(out)]) == 0  # every segment file rewritten: nothing stale
    assert "named like this run's segments" not in capsys.readouterr().err


# --- milliseconds under a t header --------------------------------------------------------------


def test_milliseconds_under_t_are_warned_about_and_time_unit_reads_them(data, tmp_path, caplog):
    seconds = write_log_csv(tmp_path / "s.csv", data)
    ms = write_log_csv(tmp_path / "ms.csv", data, t=np.round(data["t"] * 1000.0))
    assert psm_log([str(ms), "-o", str(tmp_path / "a.csv")]) == 0
    assert "t read in seconds: its median step 5 s is 0.2 Hz, slower than 1 Hz; if it is milliseconds (200 Hz), " \
           "give --time-unit ms" in caplog.text, caplog.text
    caplog.clear()
    assert psm_log([str(ms), "-o", str(tmp_path / "b.csv"), "--time-unit", "ms"]) == 0
    assert psm_log([str(seconds), "-o", str(tmp_path / "c.csv")]) == 0
    assert "slower than" not in caplog.text
    b, c = (read_table(tmp_path / n, ("t",), allow_extra=True) for n in ("b.csv", "c.csv"))
    assert_close(b.columns["t"], c.columns["t"], atol=1e-12, what="t read in ms vs seconds")
    assert_close(b.stack(JOINTS), c.stack(JOINTS), atol=0, what="positions")


def test_a_1_hz_trajectory_of_many_samples_reads_without_a_warning(data, tmp_path, caplog):
    path = write_log_csv(tmp_path / "slow.csv", {k: v[:150] for k, v in data.items()}, t=np.arange(150.0))
    assert psm_log([str(path), "-o", str(tmp_path / "o.csv")]) == 0
    assert "slower than" not in caplog.text
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv")]) == 0
    assert "slower than" not in caplog.text
    slower = write_log_csv(tmp_path / "slower.csv", {k: v[:150] for k, v in data.items()}, t=np.arange(150.0) * 1.5)
    assert psm_id([str(slower), "-o", str(tmp_path / "tau2.csv")]) == 0  # read as seconds, warned
    assert "t read in seconds: its median step 1.5 s is 0.6667 Hz, slower than 1 Hz" in caplog.text
    assert_close(read_table(tmp_path / "tau2.csv", ("t",), allow_extra=True).columns["t"], np.arange(150.0) * 1.5,
                 atol=1e-12, what="t kept in seconds")


# --- psm-wrench reads bags --------------------------------------------------------------------


def test_psm_wrench_on_a_bag_equals_psm_wrench_on_its_csv(data, tmp_path, capsys):
    rosbags_or_skip()
    stamps = EPOCH_NS + np.round(data["t"] * 1e9).astype(np.int64)
    bag = write_bag(tmp_path / "run", "ros1", stamps, data["q"], data["velocity"], data["effort"])
    csv = write_log_csv(tmp_path / "run.csv", {**data, "t": data["t"] - data["t"][0]})
    assert psm_wrench(["estimate", str(bag), "-o", str(tmp_path / "bag.csv")]) == 0, capsys.readouterr().err
    assert psm_wrench(["estimate", str(csv), "-o", str(tmp_path / "csv.csv")]) == 0, capsys.readouterr().err
    from_bag, from_csv = (read_table(tmp_path / n, ("t",), allow_extra=True) for n in ("bag.csv", "csv.csv"))
    assert from_bag.header == from_csv.header and len(from_bag) == len(data["t"])
    assert_close(from_bag.stack(from_bag.header), from_csv.stack(from_csv.header), atol=1e-9, rtol=1e-9,
                 what="wrench estimate, bag vs CSV")
