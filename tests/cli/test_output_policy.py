"""The output policy of every command: what an output path may be, and all outputs or none.

Everything happens inside ``tmp_path``: FIFOs, symbolic links and loops are made there. The
one system file looked at, ``/dev/null``, is only classified with ``os.stat`` (never opened);
writing to a stream is exercised on a FIFO instead. Run as root (CI), permission bits do not
stop a write, so the read-only refusal is checked explicitly.
"""

from __future__ import annotations

import os
import stat
import threading

import numpy as np
import pytest
from helpers import messages, one_line

from psm_model._files import OutputSet, output_target, write_bytes_atomically
from psm_model.cli.id import main as psm_id
from psm_model.cli.ik import main as psm_ik
from psm_model.cli.urdf import main as psm_urdf
from psm_model.constants import PSM_JOINTS
from psm_model.io import write_csv


def _joints(path, samples=21):
    t = np.linspace(0.0, 1.0, samples)
    q = np.zeros((samples, 7))
    q[:, 2] = 0.12 + 0.01 * np.sin(3 * t)
    q[:, 0] = 0.2 * np.sin(2 * t)
    write_csv(path, ["t", *PSM_JOINTS], np.column_stack([t, q]))
    return path


def _one_line(err: str) -> str:
    return one_line(messages(err))  # piped progress lines aside


def _snapshot(folder):
    """name -> (kind, bytes or link target) of everything in ``folder``."""
    result = {}
    for entry in sorted(os.listdir(folder)):
        path = os.path.join(folder, entry)
        info = os.lstat(path)
        if stat.S_ISLNK(info.st_mode):
            result[entry] = ("link", os.readlink(path))
        elif stat.S_ISREG(info.st_mode):
            with open(path, "rb") as handle:
                result[entry] = ("file", handle.read())
        elif stat.S_ISFIFO(info.st_mode):
            result[entry] = ("fifo", None)
        else:
            result[entry] = ("other", None)
    return result


class _FifoReader(threading.Thread):
    """Reads a FIFO to its end in the background (the reader a stream output needs)."""

    def __init__(self, path):
        super().__init__(daemon=True)
        self.path = path
        self.data = b""

    def run(self):
        with open(self.path, "rb") as handle:  # blocks until a writer opens it
            self.data = handle.read()


def _stop_reader(path, reader):
    """Unblock a reader that no writer ever came to (opening the FIFO for writing, then closing it)."""
    for _ in range(100):
        reader.join(0.1)
        if not reader.is_alive():
            return
        try:  # a blocked reader gets end-of-file when a writer comes and goes
            os.close(os.open(path, os.O_WRONLY | os.O_NONBLOCK))
        except OSError:  # no reader yet, or it is finishing; or the FIFO was replaced
            pass


# --------------------------------------------------------------------------- streams
def test_a_character_device_is_a_stream_and_never_replaced():
    info = os.stat("/dev/null")
    assert stat.S_ISCHR(info.st_mode)
    assert output_target("/dev/null", "-o") == ("stream", "/dev/null")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode) and os.stat("/dev/null").st_rdev == info.st_rdev


def test_a_fifo_output_is_written_as_a_stream_and_stays_a_fifo(tmp_path, capsys):
    joints = _joints(tmp_path / "j.csv")
    fifo = tmp_path / "efforts.fifo"
    os.mkfifo(fifo)
    reader = _FifoReader(fifo)
    reader.start()
    try:
        assert psm_id([str(joints), "-o", str(fifo)]) == 0, capsys.readouterr().err
    finally:
        _stop_reader(fifo, reader)
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)
    text = reader.data.decode()
    assert text.startswith("t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw,jaw\n") and text.count("\n") == 22
    assert sorted(os.listdir(tmp_path)) == ["efforts.fifo", "j.csv"]


@pytest.fixture
def short_fifo_wait(monkeypatch):
    monkeypatch.setattr("psm_model._files.FIFO_WAIT_S", 0.2)


def test_a_fifo_nobody_reads_is_refused_not_waited_on(tmp_path, capsys, short_fifo_wait):
    joints = _joints(tmp_path / "j.csv")
    fifo = tmp_path / "nobody.fifo"
    os.mkfifo(fifo)
    assert psm_id([str(joints), "-o", str(fifo)]) == 2
    line = _one_line(capsys.readouterr().err)
    assert line == f"psm-id: error: {fifo}: cannot write -o: a FIFO that nobody reads from", line
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


# --------------------------------------------------------------------------- links
def test_a_symlink_output_replaces_its_target_and_keeps_the_link(tmp_path, capsys):
    joints = _joints(tmp_path / "j.csv")
    (tmp_path / "real").mkdir()
    target = tmp_path / "real" / "tau.csv"
    target.write_text("old\n")
    link = tmp_path / "tau.csv"
    link.symlink_to(target)
    assert psm_id([str(joints), "-o", str(link)]) == 0, capsys.readouterr().err
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text().startswith("t,yaw,")
    assert sorted(os.listdir(tmp_path / "real")) == ["tau.csv"]  # no temporary file left beside it


@pytest.mark.parametrize("kind", ["loop", "dangling"])
def test_a_symlink_loop_or_dangling_link_as_output_is_one_line(tmp_path, capsys, kind):
    joints = _joints(tmp_path / "j.csv")
    link = tmp_path / "out.csv"
    if kind == "loop":
        (tmp_path / "other.csv").symlink_to(link)
        link.symlink_to(tmp_path / "other.csv")
    else:
        link.symlink_to(tmp_path / "missing" / "x.csv")
    before = _snapshot(tmp_path)
    assert psm_id([str(joints), "-o", str(link)]) == 2
    line = _one_line(capsys.readouterr().err)
    reason = "a symbolic link loop" if kind == "loop" else "a symbolic link to a missing file"
    assert line == f"psm-id: error: {link}: cannot write -o: {reason}", line
    assert _snapshot(tmp_path) == before


def test_a_symlink_loop_as_input_is_one_line(tmp_path, capsys):
    loop = tmp_path / "j.csv"
    loop.symlink_to(tmp_path / "k.csv")
    (tmp_path / "k.csv").symlink_to(loop)
    for command, argv in ((psm_id, [str(loop)]), (psm_ik, [str(loop)]), (psm_urdf, ["--params", str(loop)])):
        assert command(argv + ["-o", str(tmp_path / "out")]) == 2
        line = _one_line(capsys.readouterr().err)
        assert "a symbolic link loop" in line and str(loop) in line, line
    assert sorted(os.listdir(tmp_path)) == ["j.csv", "k.csv"]


# --------------------------------------------------------------------------- read-only files
def test_a_read_only_output_is_refused_even_as_root(tmp_path, capsys):
    joints = _joints(tmp_path / "j.csv")
    locked = tmp_path / "tau.csv"
    locked.write_text("keep\n")
    locked.chmod(0o444)
    assert psm_id([str(joints), "-o", str(locked)]) == 2
    line = _one_line(capsys.readouterr().err)
    assert line.startswith(f"psm-id: error: {locked}: cannot write -o: the file is read-only"), line
    assert locked.read_text() == "keep\n" and stat.S_IMODE(os.stat(locked).st_mode) == 0o444
    with pytest.raises(PermissionError) as caught:  # the library refuses it too
        write_bytes_atomically(locked, b"x")
    assert caught.value.filename == str(locked)
    assert sorted(os.listdir(tmp_path)) == ["j.csv", "tau.csv"]


def test_a_writable_file_keeps_its_mode_when_replaced(tmp_path):
    path = tmp_path / "a.csv"
    path.write_text("old\n")
    path.chmod(0o640)
    write_bytes_atomically(path, b"new\n")
    assert path.read_bytes() == b"new\n" and stat.S_IMODE(os.stat(path).st_mode) == 0o640


# --------------------------------------------------------------------------- long names
def test_a_name_of_250_characters_is_written(tmp_path, capsys):
    joints = _joints(tmp_path / "j.csv")
    out = tmp_path / ("e" * 246 + ".csv")
    assert psm_id([str(joints), "-o", str(out)]) == 0, capsys.readouterr().err
    assert out.read_text().startswith("t,yaw,")
    assert sorted(os.listdir(tmp_path)) == sorted(["j.csv", out.name])


def test_a_name_longer_than_the_file_system_allows_is_refused_before_the_work(tmp_path, capsys):
    joints = _joints(tmp_path / "j.csv")
    out = tmp_path / ("e" * 256 + ".csv")
    assert psm_id([str(joints), "-o", str(tmp_path / "tau.csv"), "--plot", str(out)]) == 2
    line = _one_line(capsys.readouterr().err)
    assert "cannot write --plot: the file name is 260 bytes long, more than the 255" in line, line
    assert sorted(os.listdir(tmp_path)) == ["j.csv"]


# --------------------------------------------------------------------------- all or nothing
def test_when_the_plot_cannot_be_written_no_output_changes(tmp_path, capsys, short_fifo_wait, monkeypatch):
    """--plot goes to a FIFO without a reader: the checks pass (a FIFO may be written), the
    write fails at the end; the CSV and the simulation report already produced stay unwritten
    and the old files stay as they were."""
    monkeypatch.chdir(tmp_path)  # anything a simulation engine might log lands here, and is seen
    joints = _joints(tmp_path / "j.csv")
    (tmp_path / "tau.csv").write_text("old efforts\n")
    (tmp_path / "r.json").write_text("{}\n")
    fifo = tmp_path / "plot.fifo"
    os.mkfifo(fifo)
    before = _snapshot(tmp_path)
    code = psm_id([str(joints), "-o", str(tmp_path / "tau.csv"), "--simulate", str(tmp_path / "r.json"),
                   "--engine", "model", "--step", "0.01", "--plot", str(fifo)])
    assert code == 2
    line = _one_line(capsys.readouterr().err)
    assert line == f"psm-id: error: {fifo}: cannot write --plot: a FIFO that nobody reads from", line
    assert _snapshot(tmp_path) == before


def test_psm_ik_commits_its_csv_and_plot_together(tmp_path, capsys, short_fifo_wait):
    (tmp_path / "j.csv").write_text("old\n")
    fifo = tmp_path / "plot.fifo"
    os.mkfifo(fifo)
    before = _snapshot(tmp_path)
    assert psm_ik(["crown", "--samples", "20", "-o", str(tmp_path / "j.csv"), "--plot", str(fifo)]) == 2
    _one_line(capsys.readouterr().err)
    assert _snapshot(tmp_path) == before


def test_an_output_set_removes_its_temporaries_when_a_later_output_fails(tmp_path):
    first = tmp_path / "a.csv"
    with pytest.raises(FileNotFoundError) as caught, OutputSet() as outputs:
        outputs.add(first, b"a\n", "-o")
        assert len(os.listdir(tmp_path)) == 1  # its temporary file
        outputs.add(tmp_path / "gone" / "b.png", b"b", "--plot")
        outputs.commit()
    assert caught.value.filename == str(tmp_path / "gone" / "b.png")
    assert os.listdir(tmp_path) == []


def test_an_output_set_commits_streams_and_files(tmp_path):
    fifo = tmp_path / "s.fifo"
    os.mkfifo(fifo)
    reader = _FifoReader(fifo)
    reader.start()
    try:
        with OutputSet() as outputs:
            outputs.add(tmp_path / "a.csv", b"file\n")
            outputs.add(fifo, b"stream\n")
            outputs.commit()
    finally:
        _stop_reader(fifo, reader)
    assert reader.data == b"stream\n" and (tmp_path / "a.csv").read_bytes() == b"file\n"
    assert sorted(os.listdir(tmp_path)) == ["a.csv", "s.fifo"]


def test_a_fifo_reader_that_goes_away_is_one_line(tmp_path, capsys):
    joints = _joints(tmp_path / "j.csv", samples=20_000)  # more than a pipe holds
    fifo = tmp_path / "out.fifo"
    os.mkfifo(fifo)

    def read_a_little():
        with open(fifo, "rb") as handle:
            handle.read(10)

    reader = threading.Thread(target=read_a_little, daemon=True)
    reader.start()
    assert psm_id([str(joints), "--gravity-only", "-o", str(fifo)]) == 2
    reader.join(10)
    line = _one_line(capsys.readouterr().err)
    assert line.startswith(f"psm-id: error: {fifo}: the reader went away"), line
    assert stat.S_ISFIFO(os.lstat(fifo).st_mode)


@pytest.mark.parametrize("name", ["new_folder/", "afile/", "afile/.", "afile/.."])
def test_an_output_that_names_a_folder_is_refused_before_any_work(tmp_path, capsys, monkeypatch, name):
    """``-o out/`` never becomes a file ``out``, nor replaces the file ``afile`` of ``afile/``."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("kept\n")
    before = _snapshot(tmp_path)
    with pytest.raises(SystemExit) as usage:  # a usage error, before any work
        psm_ik(["crown", "--samples", "5", "-o", name])
    assert usage.value.code == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "names a folder, not a file" in err, err
    assert _snapshot(tmp_path) == before


def test_files_not_written_by_a_run_are_named_five_at_most(capsys):
    """psm-log's and psm-mjcf --scene's warning (cli._outputs.warn_not_written): the first five
    names, the rest counted; no names, no line."""
    from psm_model.cli._outputs import warn_not_written

    warn_not_written("psm-log", [], "holds ")
    assert capsys.readouterr().err == ""
    names = [f"seg-{k}.csv" for k in range(1, 8)]
    warn_not_written("psm-log", names, "holds ", ", not written")
    assert capsys.readouterr().err == ("psm-log: warning: holds seg-1.csv, seg-2.csv, seg-3.csv, seg-4.csv, seg-5.csv "
                                       "and 2 more, not written\n")
