"""psm_model.io and psm_model._files: CSV details and atomic writes that name the user's path."""

from __future__ import annotations

import os

import numpy as np
import pytest
from helpers import assert_close
from scipy.spatial.transform import Rotation

from psm_model._files import write_bytes_atomically, write_text_atomically
from psm_model.errors import InputFileError
from psm_model.io import read_joint_trajectory, read_table, read_targets

JOINTS_HEADER = "t,yaw,pitch,insertion,roll,wrist_pitch,wrist_yaw"


def test_byte_order_mark_is_accepted(tmp_path):
    path = tmp_path / "bom.csv"
    path.write_bytes("\ufeff".encode() + b"t,x,y,z\n0,0.01,0.02,-0.1\n")
    table = read_table(path, ("t", "x", "y", "z"))
    assert table.header == ["t", "x", "y", "z"]
    assert_close(table.stack(["x", "y", "z"]), [[0.01, 0.02, -0.1]], atol=0, what="row after a BOM")


def test_missing_column_shows_the_header_read(tmp_path):
    path = tmp_path / "spaces.csv"
    path.write_text("t x y z\n0 0 0 -0.1\n")
    with pytest.raises(InputFileError) as caught:
        read_table(path, ("t", "x", "y", "z"))
    assert str(caught.value) == f"{path}:1: missing column 't'; required: t,x,y,z; read header ['t x y z']"


def test_a_semicolon_file_is_named_as_such(tmp_path):
    path = tmp_path / "semicolons.csv"
    path.write_text("t;x;y;z\n0;0;0;-0.1\n")
    with pytest.raises(InputFileError) as caught:
        read_table(path, ("t", "x", "y", "z"))
    assert str(caught.value) == (f"{path}:1: the columns are separated by semicolons; psm-model reads comma-separated "
                                 "files (convert it, e.g. tr ';' ',' < in > out.csv)")


@pytest.mark.parametrize("cell", ["1_0", "0.1_5", "1e1_0"])
def test_numbers_with_underscores_are_refused(cell, tmp_path):
    assert np.isfinite(float(cell))  # Python's float() accepts them: the reader must not
    path = tmp_path / "u.csv"
    path.write_text(f"t,x,y,z\n0,0,{cell},-0.1\n")
    with pytest.raises(InputFileError) as caught:
        read_table(path, ("t", "x", "y", "z"))
    assert str(caught.value) == f"{path}:2:5: column 'y': not a number: {cell!r}"


def test_every_unknown_column_is_named(tmp_path):
    path = tmp_path / "extra.csv"
    path.write_text("t,x,elbow,y,z,knee\n0,0,0,0,-0.1,0\n")
    with pytest.raises(InputFileError, match="unknown column 'elbow', 'knee'; valid: t,x,y,z"):
        read_table(path, ("t", "x", "y", "z"))


def test_joint_trajectory_carries_the_file_lines(tmp_path):
    path = tmp_path / "j.csv"
    path.write_text(f"# a comment\n{JOINTS_HEADER}\n0,0,0,0.1,0,0,0\n\n0.1,0,0,0.1,0,0,0\n")
    trajectory = read_joint_trajectory(path)
    assert trajectory.lines.tolist() == [3, 5]


@pytest.mark.parametrize("scale", [1e-200, 1e-5, 1.0, 3e150, 1e200, 1e307, 1.7e308])
@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_quaternions_of_any_finite_size_are_normalised(scale, tmp_path):
    rng = np.random.default_rng(11)
    unit = Rotation.random(5, random_state=rng).as_quat()
    path = tmp_path / "q.csv"
    rows = [f"{k},0,0,-0.1," + ",".join(repr(float(c * scale)) for c in q) for k, q in enumerate(unit)]
    path.write_text("t,x,y,z,qx,qy,qz,qw\n" + "\n".join(rows) + "\n")
    if scale < 1e-9:
        with pytest.raises(InputFileError, match=r":2: zero quaternion"):
            read_targets(path)
        return
    targets = read_targets(path)
    assert_close(targets.quaternion, unit, atol=1e-15, what=f"quaternions scaled by {scale:g}")
    assert_close(np.linalg.norm(targets.quaternion, axis=1), 1.0, atol=1e-15, what="unit norms")


def test_the_review_quaternion_row(tmp_path):
    path = tmp_path / "q.csv"
    path.write_text("t,x,y,z,qx,qy,qz,qw\n0,0,0,-0.1,1e200,0,0,1\n1,0,0,-0.1,0,0,0,0\n")
    with pytest.raises(InputFileError) as caught:
        read_targets(path)
    assert str(caught.value) == f"{path}:3: zero quaternion"
    path.write_text("t,x,y,z,qx,qy,qz,qw\n0,0,0,-0.1,1e200,0,0,1\n")
    assert_close(read_targets(path).quaternion, [[1.0, 0.0, 0.0, 1e-200]], atol=0, what="(1e200, 0, 0, 1) normalised")


def test_atomic_write_does_not_create_folders_and_names_the_target(tmp_path):
    missing = tmp_path / "no" / "such" / "x.csv"
    with pytest.raises(FileNotFoundError) as caught:
        write_text_atomically(missing, "x\n")
    assert caught.value.filename == str(missing) and "no such folder" in caught.value.strerror
    assert not (tmp_path / "no").exists()
    with pytest.raises(IsADirectoryError) as caught:
        write_bytes_atomically(tmp_path, b"x")
    assert caught.value.filename == str(tmp_path)
    a_file = tmp_path / "file.csv"
    a_file.write_text("keep\n")
    with pytest.raises(OSError) as caught:
        write_text_atomically(a_file / "x.csv", "x\n")
    assert caught.value.filename == str(a_file / "x.csv") and "not a folder" in caught.value.strerror
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file.csv"] and a_file.read_text() == "keep\n"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_atomic_write_into_a_read_only_folder_names_the_target(tmp_path):
    folder = tmp_path / "locked"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        with pytest.raises(PermissionError) as caught:
            write_text_atomically(folder / "x.csv", "x\n")
        assert caught.value.filename == str(folder / "x.csv")
    finally:
        folder.chmod(0o700)
    assert list(folder.iterdir()) == []


def test_line_endings_and_a_byte_order_mark_read_alike_while_streaming(tmp_path):
    rows = ["t,x,y,z", "0,0.01,0.02,-0.1", "# a comment", "1,0.03,0.04,-0.1"]
    tables = []
    for k, ending in enumerate(["\n", "\r\n", "\r"]):
        path = tmp_path / f"t{k}.csv"
        path.write_bytes(b"\xef\xbb\xbf" + ending.join(rows).encode() + ending.encode())
        tables.append(read_table(path, ("t", "x", "y", "z")))
    for table in tables:
        assert table.header == ["t", "x", "y", "z"] and list(table.lines) == [2, 4]
        assert table.stack(["x", "y"]).tolist() == [[0.01, 0.02], [0.03, 0.04]]
    bad = tmp_path / "bad.csv"
    bad.write_bytes(b"t,x,y,z\r0,0,0,0\r1,0,zz,0\r")
    with pytest.raises(InputFileError, match=r"bad.csv:3:5: column 'y': not a number: 'zz'$"):
        read_table(bad, ("t", "x", "y", "z"))


def test_a_table_larger_than_one_block_of_rows_is_read_whole(tmp_path):
    t = np.arange(10_000) * 0.001
    path = tmp_path / "long.csv"
    path.write_text("t,x,y,z\n" + "".join(f"{v!r},{v!r},0,-0.1\n" for v in t.tolist()))
    table = read_table(path, ("t", "x", "y", "z"))
    assert table.columns["t"].tolist() == t.tolist() and table.columns["x"].tolist() == t.tolist()
    assert table.lines[0] == 2 and table.lines[-1] == 10_001


def _chattr(flag: str, path) -> bool:
    import shutil
    import subprocess

    if shutil.which("chattr") is None:
        return False
    return subprocess.run(["chattr", flag, str(path)], capture_output=True).returncode == 0


@pytest.mark.parametrize("attribute", ["+i", "+a"])
def test_outputs_are_all_or_nothing_when_a_later_rename_is_refused(tmp_path, attribute):
    """The first output is not replaced when the second cannot be (an immutable or append-only file)."""
    from psm_model._files import OutputSet

    first, second = tmp_path / "tau.csv", tmp_path / "report.json"
    first.write_text("old efforts\n")
    second.write_text("old report\n")
    if not _chattr(attribute, second):
        pytest.skip("chattr is not available or not allowed on this file system")
    try:
        with pytest.raises(OSError) as raised:
            with OutputSet() as outputs:
                outputs.add(first, b"new efforts\n", "-o")
                outputs.add(second, b"new report\n", "--simulate")
                outputs.commit()
        assert raised.value.filename == str(second)  # the path given, never a temporary file
        assert first.read_text() == "old efforts\n" and second.read_text() == "old report\n"
        assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json", "tau.csv"]  # no temporaries left
    finally:
        _chattr(attribute.replace("+", "-"), second)


def test_an_output_that_became_a_folder_before_the_commit_leaves_every_output_as_it_was(tmp_path):
    from psm_model._files import OutputSet

    first, second = tmp_path / "tau.csv", tmp_path / "plot.png"
    first.write_text("old efforts\n")
    with pytest.raises(OSError) as raised:
        with OutputSet() as outputs:
            outputs.add(first, b"new efforts\n", "-o")
            outputs.add(second, b"png", "--plot")
            second.mkdir()
            (second / "inside").write_text("x")
            outputs.commit()
    assert raised.value.filename == str(second)
    assert first.read_text() == "old efforts\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plot.png", "tau.csv"]


def test_a_named_fifo_nobody_writes_to_is_refused_and_one_with_a_writer_is_read(tmp_path, monkeypatch):
    """A plain open of a FIFO with no writer would wait for ever: the input policy waits FIFO_WAIT_S."""
    import threading

    from psm_model import _files
    from psm_model.errors import InputFileError

    fifo = tmp_path / "in.csv"
    os.mkfifo(fifo)
    monkeypatch.setattr(_files, "FIFO_WAIT_S", 0.2)
    with pytest.raises(InputFileError, match=r"in\.csv: a FIFO nobody writes to \(waited 0\.2 s\)"):
        _files.read_input_bytes(fifo)
    payload = b"t,yaw\n" + b"0,0\n" * 50_000  # more than a pipe's buffer: read past the probe's first bytes

    def write():
        with open(fifo, "wb") as handle:  # opens once the reader has (a FIFO's rendezvous)
            handle.write(payload)

    writer = threading.Thread(target=write)
    writer.start()
    data, label = _files.read_input_bytes(fifo)
    writer.join(timeout=30)
    assert data == payload and label == str(fifo)
