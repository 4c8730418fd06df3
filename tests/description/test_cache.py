"""The URDF cache is optional and bounded: a cache that cannot be used never breaks a command.

Each case runs the installed psm-urdf in a fresh process with the cache pointed somewhere
hostile, checks that it succeeds with at most one warning line, writes the same URDF as with a
good cache, and leaves no private folder behind.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from psm_model.description import render_urdf

SCRIPT = str(Path(sys.executable).with_name("psm-urdf"))


def _run(tmp_path: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    environment = {k: v for k, v in os.environ.items() if k not in ("PSM_MODEL_CACHE", "XDG_CACHE_HOME")}
    environment.update(env)
    environment["TMPDIR"] = str(tmp_path / "tmp")
    (tmp_path / "tmp").mkdir(exist_ok=True)
    return subprocess.run([SCRIPT, "--model", "simplified", "--params", "rbe501", "-o", str(tmp_path / "u.urdf")],
                          capture_output=True, text=True, timeout=300, env=environment, cwd=tmp_path)


@pytest.fixture(scope="module")
def expected() -> str:
    return render_urdf("simplified", params="rbe501")


def _check(done: subprocess.CompletedProcess, tmp_path: Path, expected: str, warned: bool) -> None:
    assert done.returncode == 0, done.stderr
    warnings = [line for line in done.stderr.splitlines() if "warning" in line]
    assert len(warnings) == (1 if warned else 0), done.stderr
    assert "Traceback" not in done.stderr
    assert (tmp_path / "u.urdf").read_text() == expected
    assert list((tmp_path / "tmp").iterdir()) == [], "a private folder or temporary file was left behind"


@pytest.mark.parametrize("setting", ["file", "devnull", "unknown_user", "not_absolute", "proc"])
def test_an_unusable_cache_folder_is_skipped_with_one_warning(tmp_path, expected, setting):
    (tmp_path / "a_file").write_text("not a folder\n")
    env = {"file": {"XDG_CACHE_HOME": str(tmp_path / "a_file")}, "devnull": {"PSM_MODEL_CACHE": "/dev/null"},
           "unknown_user": {"PSM_MODEL_CACHE": "~nosuchuser_psm_model/cache"},
           "not_absolute": {"PSM_MODEL_CACHE": "relative/cache"}, "proc": {"PSM_MODEL_CACHE": "/proc/psm-model"}}
    _check(_run(tmp_path, env[setting]), tmp_path, expected, warned=True)
    assert not (tmp_path / "relative").exists()


def _entry_name(cache: Path) -> str:
    (entry,) = cache.glob("psm_simplified_*.urdf")
    return entry.name


@pytest.mark.parametrize("damage", ["zero_symlink", "fifo", "folder", "truncated"])
def test_a_damaged_entry_is_not_read_and_the_command_works(tmp_path, expected, damage):
    cache = tmp_path / "cache"
    _check(_run(tmp_path, {"PSM_MODEL_CACHE": str(cache)}), tmp_path, expected, warned=False)
    entry = cache / _entry_name(cache)
    entry.unlink()
    if damage == "zero_symlink":
        entry.symlink_to("/dev/zero")
    elif damage == "fifo":
        os.mkfifo(entry)
    elif damage == "folder":
        entry.mkdir()
        (entry / "inside").write_text("x")
    else:
        entry.write_text(expected[:100])
    done = _run(tmp_path, {"PSM_MODEL_CACHE": str(cache)})
    assert done.returncode == 0 and "Traceback" not in done.stderr, done.stderr
    assert (tmp_path / "u.urdf").read_text() == expected
    if damage in ("folder", "truncated"):  # ours to repair: the next run finds a good entry again
        assert entry.is_file() and entry.read_text() == expected


def test_a_killed_renders_folders_are_removed_by_a_later_render(tmp_path, expected):
    """A render's or a pipe copy's temporary folder left by SIGKILL is removed once an hour old."""
    stale_time = os.stat(tmp_path).st_mtime - 2 * 3600
    (tmp_path / "tmp").mkdir()
    left = {}
    for name in ("psm-model-render-killed", "psm-model-params-killed", "psm-model-render-recent", "other-killed"):
        folder = tmp_path / "tmp" / name
        folder.mkdir()
        (folder / "params.yaml").write_text("x")
        left[name] = folder
    for name in ("psm-model-render-killed", "psm-model-params-killed", "other-killed"):
        os.utime(left[name], (stale_time, stale_time))
    done = _run(tmp_path, {"PSM_MODEL_CACHE": str(tmp_path / "fresh-cache")})  # a miss: xacro runs
    assert done.returncode == 0 and "warning" not in done.stderr, done.stderr
    assert (tmp_path / "u.urdf").read_text() == expected
    remaining = sorted(p.name for p in (tmp_path / "tmp").iterdir())
    assert remaining == ["other-killed", "psm-model-render-recent"], remaining


def test_an_entry_or_folder_others_may_write_is_not_trusted(tmp_path, expected):
    cache = tmp_path / "cache"
    _check(_run(tmp_path, {"PSM_MODEL_CACHE": str(cache)}), tmp_path, expected, warned=False)
    (entry,) = cache.glob("*.urdf")
    os.chmod(entry, 0o666)
    done = _run(tmp_path, {"PSM_MODEL_CACHE": str(cache)})
    assert done.returncode == 0 and "others may write it; not read" in done.stderr, done.stderr
    assert (tmp_path / "u.urdf").read_text() == expected
    os.chmod(cache, 0o777)
    done = _run(tmp_path, {"PSM_MODEL_CACHE": str(cache)})
    assert done.returncode == 0 and "is not a folder this user owns and alone may write" in done.stderr, done.stderr
    assert (tmp_path / "u.urdf").read_text() == expected
