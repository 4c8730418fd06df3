"""The input policy and the messages of every command: bounded inputs, one escaped line.

Inputs are made in ``tmp_path``; the one device used, ``/dev/zero``, is only refused (its
``os.stat`` is read, it is never opened).
"""

from __future__ import annotations

import io
import logging
import os
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
from helpers import one_line

from psm_model import io as psm_io
from psm_model.cli._common import _CommandFormatter, report_errors
from psm_model.cli.id import main as psm_id
from psm_model.cli.ik import main as psm_ik
from psm_model.cli.view import main as psm_view
from psm_model.errors import InputFileError
from psm_model.constants import PSM_JOINTS
from psm_model.description import urdf_directory
from psm_model.io import read_joint_trajectory, read_table, write_csv


def _joints(path, samples=21):
    t = np.linspace(0.0, 1.0, samples)
    q = np.zeros((samples, 7))
    q[:, 2] = 0.12
    q[:, 0] = 0.2 * np.sin(2 * t)
    write_csv(path, ["t", *PSM_JOINTS], np.column_stack([t, q]))
    return path


# --------------------------------------------------------------------------- what an input may be
def test_a_character_device_input_is_refused_without_reading_it(tmp_path, capsys):
    assert psm_id(["/dev/zero", "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == ("psm-id: error: /dev/zero: a character device, not a CSV file: give a file, a pipe or - "
                    "for stdin"), line
    assert os.listdir(tmp_path) == []


def test_a_directory_input_is_refused(tmp_path, capsys):
    assert psm_ik([str(tmp_path), "-o", str(tmp_path / "j.csv")]) == 2
    assert "is a directory, not a CSV file" in one_line(capsys.readouterr().err)


def test_a_pipe_given_on_purpose_is_read(tmp_path, capsys):
    source = _joints(tmp_path / "j.csv").read_bytes()
    fifo = tmp_path / "joints.fifo"
    os.mkfifo(fifo)

    def feed():
        with open(fifo, "wb") as handle:
            handle.write(source)

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    assert psm_id([str(fifo), "-o", str(tmp_path / "tau.csv")]) == 0, capsys.readouterr().err
    writer.join(10)
    assert (tmp_path / "tau.csv").read_text().count("\n") == 22


def test_a_params_pipe_is_read_once_by_psm_id(tmp_path, capsys):
    """psm-id loads the model twice (both backends may need it): a pipe can be read only once,
    so it is copied; the efforts equal those from the same set given as a file."""
    joints = _joints(tmp_path / "j.csv")
    shipped = urdf_directory() / "params" / "rbe501.yaml"
    payload = shipped.read_text().replace("mass: 2.0", "mass: 2.5", 1).encode()
    (tmp_path / "p.yaml").write_bytes(payload)
    fifo = tmp_path / "params.fifo"
    os.mkfifo(fifo)

    def feed():
        with open(fifo, "wb") as handle:
            handle.write(payload)

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    assert psm_id([str(joints), "--params", str(fifo), "--backend", "poe", "-o", str(tmp_path / "a.csv")]) == 0, \
        capsys.readouterr().err
    writer.join(10)
    assert psm_id([str(joints), "--params", str(tmp_path / "p.yaml"), "--backend", "poe",
                   "-o", str(tmp_path / "b.csv")]) == 0
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    default = tmp_path / "c.csv"
    assert psm_id([str(joints), "--backend", "poe", "-o", str(default)]) == 0
    assert default.read_bytes() != (tmp_path / "a.csv").read_bytes()  # the edited mass was used


def test_stdin_is_read_for_a_dash(tmp_path, capsys, monkeypatch):
    source = _joints(tmp_path / "j.csv").read_bytes()
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(source)))
    assert psm_id(["-", "-o", str(tmp_path / "tau.csv")]) == 0, capsys.readouterr().err
    expected = tmp_path / "expected.csv"
    assert psm_id([str(tmp_path / "j.csv"), "-o", str(expected)]) == 0
    assert (tmp_path / "tau.csv").read_bytes() == expected.read_bytes()


# --------------------------------------------------------------------------- bounds
def test_a_file_larger_than_the_byte_limit_is_refused_before_it_is_read(tmp_path, monkeypatch, capsys):
    path = _joints(tmp_path / "j.csv")
    size = path.stat().st_size
    monkeypatch.setattr("psm_model._files.MAX_INPUT_BYTES", size - 1)
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == f"psm-id: error: {path}: {size:,} bytes, larger than {size - 1:,}, the limit for a CSV file"


def test_a_stream_growing_past_the_byte_limit_is_cut_off(tmp_path):
    fifo = tmp_path / "endless.fifo"
    os.mkfifo(fifo)
    stop = threading.Event()

    def feed():  # an endless stream of valid rows
        try:
            with open(fifo, "wb") as handle:
                handle.write(b"t,x,y,z\n")
                k = 0
                while not stop.is_set():
                    handle.write(b"".join(b"%d,0.01,0.01,-0.1\n" % (k + i) for i in range(1000)))
                    k += 1000
        except BrokenPipeError:
            pass

    writer = threading.Thread(target=feed, daemon=True)
    writer.start()
    try:
        with pytest.raises(InputFileError) as caught:
            read_table(fifo, ("t", "x", "y", "z"), max_bytes=200_000)
    finally:
        stop.set()
    writer.join(10)
    assert str(caught.value) == f"{fifo}: larger than 200,000 bytes, the limit for a CSV file"


def test_more_rows_than_the_cap_are_refused_at_the_first_extra_row(tmp_path, monkeypatch, capsys):
    path = _joints(tmp_path / "j.csv", samples=21)
    monkeypatch.setattr(psm_io, "MAX_ROWS", 20)
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == f"psm-id: error: {path}:22: more than 20 data rows, the limit for a CSV file", line
    monkeypatch.setattr(psm_io, "MAX_ROWS", 21)
    assert len(read_joint_trajectory(path).t) == 21


def test_a_header_of_many_columns_is_refused_in_one_short_line(tmp_path, capsys):
    path = tmp_path / "wide.csv"
    path.write_text(",".join(["t", *PSM_JOINTS] + [f"c{k}" for k in range(200_000)]) + "\n" + "0," * 200_007 + "0\n")
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == f"psm-id: error: {path}:1: 200,008 columns in the header, more than 1,000", line


def test_unknown_and_duplicate_columns_are_named_briefly(tmp_path):
    path = tmp_path / "extra.csv"
    names = ["t", "x", "y", "z"] + [f"extra{k}" for k in range(900)]
    path.write_text(",".join(names) + "\n" + ",".join("0" for _ in names) + "\n")
    with pytest.raises(InputFileError) as caught:
        read_table(path, ("t", "x", "y", "z"))
    message = str(caught.value)
    assert "unknown column 'extra0', 'extra1', 'extra2' (and 897 more); valid: t,x,y,z" in message
    assert len(message) < 300
    path.write_text("t,x,y,z," + "w," * 500 + "t\n")
    with pytest.raises(InputFileError, match=r":1: duplicate column 'w'$"):
        read_table(path, ("t", "x", "y", "z"), allow_extra=True)


def test_a_huge_cell_or_header_is_not_echoed_whole(tmp_path, capsys):
    cell = "9" * 10_000_000
    path = tmp_path / "huge.csv"
    path.write_text("t,x,y,z\n0,0.01,0.01,-0.1\n1," + cell + ",0.01,-0.1\n")
    assert psm_ik([str(path), "-o", str(tmp_path / "j.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"psm-ik: error: {path}:3:3: column 'x': not a number: '9999") and len(line) < 400, line
    assert "(10,000,000 characters)" in line
    header = tmp_path / "header.csv"
    header.write_text("t" + "x" * 10_000_000 + ",y\n0,1\n")
    assert psm_ik([str(header), "-o", str(tmp_path / "j.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert "missing column 't'" in line and len(line) < 400, line


def test_a_non_utf8_csv_names_the_line_and_column(tmp_path, capsys):
    path = tmp_path / "latin.csv"
    path.write_bytes(b"t,x,y,z\n0,0.01,0.01,-0.1\n1,0.01,\xe90.01,-0.1\n")
    assert psm_ik([str(path), "-o", str(tmp_path / "j.csv")]) == 2
    assert one_line(capsys.readouterr().err) == f"psm-ik: error: {path}:3:8: not UTF-8 text (byte 0xe9)"


# --------------------------------------------------------------------------- messages
def test_a_file_name_with_a_newline_or_escape_code_is_escaped(tmp_path, capsys):
    name = tmp_path / "evil\n\x1b[31mred.csv"
    assert psm_id([str(name), "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == f"psm-id: error: {tmp_path}/evil\\n\\x1b[31mred.csv: no such file", line
    bad_output = tmp_path / "no\rfolder" / "x.csv"
    assert psm_id([str(_joints(tmp_path / "j.csv")), "-o", str(bad_output)]) == 2
    line = one_line(capsys.readouterr().err)
    assert "no\\rfolder" in line and "\r" not in line, line


def test_summaries_escape_file_names_too(tmp_path, capsys):
    targets = tmp_path / "tar\ngets.csv"
    targets.write_text("t,x,y,z\n0,0.01,0.01,-0.1\n1,0.01,0.02,-0.1\n")
    out = tmp_path / "jo\x1bints.csv"
    assert psm_ik([str(targets), "-o", str(out)]) == 0, capsys.readouterr().err
    captured = capsys.readouterr()
    assert captured.out.count("\n") == 1 and "\x1b" not in captured.out, captured.out
    assert "tar\\ngets.csv: 2 samples" in captured.out and "jo\\x1bints.csv" in captured.out
    assert psm_id([str(out), "-o", str(tmp_path / "e\nfforts.csv")]) == 0
    captured = capsys.readouterr()
    assert captured.out.count("\n") == 2 and "e\\nfforts.csv" in captured.out, captured.out


def test_a_non_utf8_file_name_is_escaped_not_a_crash(tmp_path, capsys):
    name = os.fsdecode(os.fsencode(str(tmp_path)) + b"/caf\xe9.csv")
    assert psm_id([name, "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == f"psm-id: error: {tmp_path}/caf\\udce9.csv: no such file", line


def test_overflowing_derived_rates_name_the_line_of_the_sample_to_blame(tmp_path, capsys):
    path = _joints(tmp_path / "j.csv")
    lines = path.read_text().splitlines()
    cells = lines[7].split(",")
    cells[2] = "1e307"  # pitch of the 7th sample (line 8): the spline through it overflows everywhere
    lines[7] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)  # refused at its line by the bound of every joint log
    assert line == (f"psm-id: error: {path}:8: the position of pitch is 1e+307, beyond 400 rad or m: a corrupt "
                    "sample or a unit mix-up"), line
    cells[2] = "399"  # within the bound, yet a spline through it is still far beyond any PSM's motion
    lines[7] = ",".join(cells)
    path.write_text("\n".join(lines) + "\n")
    assert psm_id([str(path), "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line.startswith(f"psm-id: error: {path}:") and "pitch" in line, line
    rates = tmp_path / "rates.csv"
    t = np.linspace(0, 1, 5)
    q = np.zeros((5, 7))
    v = np.zeros((5, 7))
    v[3, 1] = 1e308  # a given velocity no PSM reaches: refused at its own line, before any rate is derived
    write_csv(rates, ["t", *PSM_JOINTS, *[f"{j}_vel" for j in PSM_JOINTS]], np.column_stack([t, q, v]))
    assert psm_id([str(rates), "-o", str(tmp_path / "tau.csv")]) == 2
    line = one_line(capsys.readouterr().err)
    assert line == f"psm-id: error: {rates}:5: the velocity of pitch is 1e+308, beyond 1000 rad/s or m/s: " \
                   "a corrupt sample or a unit mix-up", line
    assert sorted(os.listdir(tmp_path)) == ["j.csv", "rates.csv"]


def test_negative_numbers_with_an_exponent_are_values_not_options(tmp_path, capsys):
    path = _joints(tmp_path / "j.csv")
    assert psm_id([str(path), "--gravity-only", "--gravity", "0", "0", "-9.81e0", "-o", str(tmp_path / "a.csv")]) == 0
    assert psm_id([str(path), "--gravity-only", "--gravity", "0", "0", "-9.81", "-o", str(tmp_path / "b.csv")]) == 0
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()
    capsys.readouterr()
    with pytest.raises(SystemExit) as stop:
        psm_id([str(path), "--gravity", "0", "0", "-inf"])
    assert stop.value.code == 2
    assert "argument --gravity: not finite: '-inf'" in one_line(capsys.readouterr().err)


def test_threads_are_bounded_before_any_thread_starts(tmp_path, capsys):
    path = _joints(tmp_path / "j.csv")
    with pytest.raises(SystemExit) as stop:
        psm_id([str(path), "--threads", "100000"])
    assert stop.value.code == 2
    line = one_line(capsys.readouterr().err)
    limit = max(1, min(64, 4 * (os.cpu_count() or 1)))
    assert line.startswith(f"psm-id: error: argument --threads: must be an integer from 1 to {limit}: '100000'")


def test_library_warnings_carry_the_command_name_onone_line():
    record = logging.LogRecord("psm_model.simulation", logging.WARNING, __file__, 1,
                               "simulation diverged at t = %g s:\n%s", (1.5, "state\x1b[0m too large"), None)

    @report_errors("psm-x")
    def main(argv=None):
        return _CommandFormatter("%(message)s").format(record)

    formatted = main([])
    assert formatted == "psm-x: warning: simulation diverged at t = 1.5 s:\\nstate\\x1b[0m too large"


def test_a_library_warning_starts_with_the_command_name(tmp_path):
    """A diverging simulation (absurd gains) logs warnings from the library: each names psm-id."""
    path = _joints(tmp_path / "j.csv")
    script = str(Path(sys.executable).with_name("psm-id"))
    run = subprocess.run([script, str(path), "-o", str(tmp_path / "tau.csv"), "--simulate", str(tmp_path / "r.json"),
                          "--engine", "model", "--kp", "1e12", "--kd", "1e6", "--step", "0.05"],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert run.returncode == 0, run.stderr
    warnings = [line for line in run.stderr.splitlines() if ": warning: " in line]
    assert any("simulation diverged" in line for line in warnings), run.stderr
    assert all(line.startswith("psm-id: warning: ") for line in warnings), run.stderr


def test_a_closed_stdout_is_refused_before_the_work(tmp_path):
    path = _joints(tmp_path / "j.csv")
    script = str(Path(sys.executable).with_name("psm-id"))
    run = subprocess.run(["sh", "-c", 'exec "$0" "$@" >&-', script, str(path)], capture_output=False,
                         stderr=subprocess.PIPE, text=True, timeout=120)
    assert run.returncode == 2
    assert one_line(run.stderr) == ("psm-id: error: <stdout>: stdout is closed: psm-id writes its results there; "
                                     "give -o FILE where it takes one, or redirect it (> FILE, > /dev/null)")
    assert sorted(os.listdir(tmp_path)) == ["j.csv"]


def test_a_closed_stdout_in_process(tmp_path, capsys, monkeypatch):
    path = _joints(tmp_path / "j.csv")
    monkeypatch.setattr(sys, "stdout", None)
    for command, argv in ((psm_id, [str(path)]), (psm_ik, ["crown"])):
        assert command(argv) == 2
        assert "stdout is closed" in one_line(capsys.readouterr().err)


def test_psm_view_refuses_a_device_input(tmp_path, capsys):
    assert psm_view(["/dev/zero", "--html", str(tmp_path / "a.html")]) == 2
    assert "a character device, not a CSV file" in one_line(capsys.readouterr().err)
    assert os.listdir(tmp_path) == []


def test_psm_view_refuses_a_urdf_that_is_not_a_regular_file(tmp_path, capsys):
    joints = _joints(tmp_path / "j.csv")
    fifo = tmp_path / "psm.fifo"
    os.mkfifo(fifo)
    for urdf, kind in (("/dev/zero", "a character device"), (str(fifo), "a pipe"), (str(tmp_path), "")):
        assert psm_view([str(joints), "--urdf", urdf, "--html", str(tmp_path / "a.html")]) == 2
        line = one_line(capsys.readouterr().err)
        wanted = f"{kind}, not a URDF file: give a regular file" if kind else "is a directory, not a URDF file"
        assert line == f"psm-view: error: {urdf}: {wanted}", line
    assert sorted(os.listdir(tmp_path)) == ["j.csv", "psm.fifo"]
