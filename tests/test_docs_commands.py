"""Every shell command of the README and the docs runs as written.

Each page's fenced ``bash``, ``sh`` and ``console`` blocks (a console block's ``$ `` lines) are
split into commands (``\\`` continuations and quoted newlines joined) and run in order, each with
``bash -c``, in one temporary folder per page, with the installed console scripts first on
``PATH``. The folder holds what the commands name: the Quick start's ``crown_joints.csv`` and
``j.csv``; ``my_log.csv`` and its kin, which are the shared dVRK logs (read, never copied into the
repository); bags written with rosbags from those logs; a copy of a shipped parameter set as
``my_arm.yaml``; the reference controller files under ``$SAW``; the official URDF as
``PSM1.urdf``; and ``$HOME`` holds the reference dvrk_model meshes where the docs look for them.

A command exits 0, or the code its comment names (``# exit 3``), and every file it names with
``-o`` exists afterwards; a ``python -c`` line whose comment is a number prints that number. A
live ``psm-view`` (no ``--html``) must print its URL, and Ctrl-C (SIGINT) must then stop it
with exit 130. Three kinds of line are the machine's setup this test runs inside and are
not run: ``python3 -m venv``, ``pip install`` and ``pytest``. A block that cannot run here (it
opens a window or a live server, or needs ROS) is preceded by ``<!-- not run: REASON -->``, the
python test's marker; a test keeps those few and explained. The pages whose commands take
minutes (identification fits, the excitation design, the scripts, simulations) are marked slow.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
REFERENCE = ROOT.parent / "shared" / "reference"
BIN = Path(sys.executable).parent
PAGES = ["README.md"] + sorted(str(p.relative_to(ROOT)) for p in (ROOT / "docs").glob("*.md"))
_BLOCK = re.compile(r"^(?: *(<!-- not run: (.*?) -->)\n)?( *)```(bash|sh|console)\n(.*?)^\3```", flags=re.S | re.M)
_SETUP = re.compile(r"^(python3 -m venv|pip install|pytest)\b")
#: pages whose commands take minutes on 2 shared cores (identification fits, the excitation
#: design, the scripts, simulations): run by the slow test
SLOW_PAGES = ("README.md", "docs/cli.md", "docs/dynamics.md", "docs/identification.md", "docs/index.md",
              "docs/validation.md", "docs/viewer.md")
_EXIT = re.compile(r"#\s*exit (\d+)")
#: ``python -c "..."   # 7``: the value the command prints
_PRINTS = re.compile(r"^python -c .*#\s*(-?\d+)\s*$", flags=re.S)
_TIMEOUT = 300


def _logical_lines(source: str) -> list[str]:
    """The commands of a block: continuation lines and lines inside an open quote joined."""
    commands: list[str] = []
    pending, joiner = "", ""
    for line in source.splitlines():
        pending, joiner = f"{pending}{joiner}{line}" if pending else line, "\n"
        if pending.endswith("\\"):  # a continuation: bash reads the two lines as one
            pending, joiner = pending[:-1], ""
            continue
        try:
            shlex.split(pending, comments=True)
        except ValueError:  # an open quotation: the command goes on
            continue
        if pending.strip():
            commands.append(pending.strip())
        pending = ""
    assert not pending, f"an unfinished command: {pending!r}"
    return commands


def _blocks(page: str) -> list[tuple[str | None, list[str]]]:
    """(reason it is not run or None, commands) of each shell block of ``page``."""
    text = (ROOT / page).read_text()
    blocks = []
    for match in _BLOCK.finditer(text):
        source = re.sub(rf"^{match.group(3)}", "", match.group(5), flags=re.M)
        if match.group(4) == "console":
            source = "\n".join(line[2:] for line in source.splitlines() if line.startswith("$ "))
        blocks.append((match.group(2), _logical_lines(source)))
    return blocks


def _commands(page: str) -> list[str]:
    """The commands of ``page`` this test runs, in order."""
    return [command for reason, commands in _blocks(page) if reason is None for command in commands
            if not _SETUP.match(command)]


PAGES_WITH_COMMANDS = [pytest.param(page, marks=[pytest.mark.slow] if page in SLOW_PAGES else [])
                       for page in PAGES if _commands(page)]


def _outputs(command: str) -> list[str]:
    """The paths ``command`` names with ``-o`` / ``--output``."""
    words = shlex.split(command, comments=True)
    return [words[k + 1] for k, word in enumerate(words[:-1]) if word in ("-o", "--output")]


def _log_columns(path: Path) -> tuple[list[str], np.ndarray]:
    header = path.read_text().split("\n", 1)[0].split(",")
    return header, np.loadtxt(path, delimiter=",", skiprows=1)


def _write_bags(folder: Path, log: Path) -> None:
    """run.bag, run1.bag, run2.bag (ROS 1), run2_ros2_folder (sqlite3), run3.mcap (a lone mcap file) and
    ros2_run_folder (mcap, /PSM2, 70 s: the log forwards, backwards and forwards again)."""
    pytest.importorskip("rosbags", reason="needs the 'bags' extra: pip install 'psm-model[bags]'")
    from recordings.bag_writer import EPOCH_NS, write_bag

    _, data = _log_columns(log)
    t, q, velocity, effort = data[:, 0], data[:, 1:8], data[:, 8:15], data[:, 15:22]
    stamps = EPOCH_NS + np.round(t * 1e9).astype(np.int64)
    for name in ("run", "run1", "run2"):
        write_bag(folder / name, "ros1", stamps, q, velocity, effort)
    write_bag(folder / "run2_ros2_folder", "sqlite3", stamps, q, velocity, effort)
    ros2_folder = write_bag(folder / "run3_bag", "mcap", stamps, q, velocity, effort)
    shutil.move(next(ros2_folder.glob("*.mcap")), folder / "run3.mcap")  # the lone file, no metadata.yaml
    shutil.rmtree(ros2_folder)
    long = np.concatenate([np.arange(len(t)), np.arange(len(t) - 2, 0, -1), np.arange(len(t) // 3)])
    sign = np.concatenate([np.ones(len(t)), -np.ones(len(t) - 2), np.ones(len(t) // 3)])[:, None]
    step = np.median(np.diff(t))
    long_stamps = EPOCH_NS + np.round(np.arange(len(long)) * step * 1e9).astype(np.int64)
    write_bag(folder / "ros2_run_folder", "mcap", long_stamps, q[long], sign * velocity[long], effort[long], arm="PSM2")


def _prepare(folder: Path, commands: list[str]) -> dict[str, str]:
    """Fill ``folder`` with the files the docs' commands name; the environment to run them in."""
    from psm_model.cli.ik import main as psm_ik
    from psm_model.description.resources import urdf_directory
    from psm_model.trajectory import circle

    logs = REFERENCE / "dvrk_logs"
    needed = [logs / "wpi_psm_excitation1_2018.csv", logs / "wpi_psm_excitation1_2019.csv",
              REFERENCE / "saw" / "PSM_Si_physical.json", REFERENCE / "dvrk_model_PSM1_400006.urdf",
              REFERENCE / "dvrk_model_meshes"]
    missing = [str(path) for path in needed if not path.exists()]
    if missing:
        pytest.skip(f"the docs' commands read the shared reference, absent here: {', '.join(missing)}")
    assert psm_ik(["crown", "-o", str(folder / "crown_joints.csv")]) == 0
    shutil.copy(folder / "crown_joints.csv", folder / "j.csv")
    path = circle(samples=50)
    targets = np.column_stack([path.t, path.position])
    for name in ("my_targets.csv", "targets.csv", "circle_targets.csv"):
        np.savetxt(folder / name, targets, delimiter=",", header="t,x,y,z", comments="", fmt="%.9g")
    for name in ("my_log.csv", "todays_log.csv", "log_pp.csv"):
        (folder / name).symlink_to(logs / "wpi_psm_excitation1_2018.csv")
    for name in ("my_other_log.csv", "my_third_log.csv"):
        (folder / name).symlink_to(logs / "wpi_psm_excitation1_2019.csv")
    header, data = _log_columns(logs / "wpi_psm_excitation1_2019.csv")
    data[:, 0] = 1_530_000_000e9 + np.round(data[:, 0] * 1e9)
    np.savetxt(folder / "psm1_js.csv", data, delimiter=",", header=",".join(header), comments="", fmt="%.17g")
    shutil.copy(urdf_directory() / "params" / "wpi2018.yaml", folder / "my_arm.yaml")
    shutil.copy(REFERENCE / "saw" / "PSM_Si_physical.json", folder)
    shutil.copy(REFERENCE / "dvrk_model_PSM1_400006.urdf", folder / "PSM1.urdf")
    saw = folder / "saw"
    (saw / "share" / "kinematic").mkdir(parents=True)
    shutil.copy(REFERENCE / "saw" / "PSM_Si_physical.json", saw / "share" / "kinematic")
    home = folder / "home"
    for meshes in (home / "dvrk_model" / "meshes", home / "catkin_ws" / "src" / "dvrk_model" / "meshes"):
        meshes.parent.mkdir(parents=True)
        meshes.symlink_to(REFERENCE / "dvrk_model_meshes")
    (folder / "scripts").symlink_to(ROOT / "scripts")
    (folder / "docs").mkdir()
    shutil.copy(ROOT / "docs" / "validation.md", folder / "docs")
    if any(re.search(r"\.bag\b|\.mcap\b|_folder\b", command) for command in commands):
        _write_bags(folder, logs / "wpi_psm_excitation1_2018.csv")
    return {**os.environ, "PATH": f"{BIN}{os.pathsep}{os.environ.get('PATH', '')}", "HOME": str(home),
            "SAW": str(saw), "MPLBACKEND": "Agg"}


def _live_view(command: str) -> bool:
    words = shlex.split(command, comments=True)
    return words[0] == "psm-view" and "--html" not in words and "&&" not in words


def _run_live_view(page: str, command: str, folder: Path, env: dict[str, str]) -> None:
    """A live ``psm-view`` serves until Ctrl-C: its URL on stdout, then SIGINT stops it with exit 130."""
    view = subprocess.Popen(shlex.split(command, comments=True), cwd=folder, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, stdin=subprocess.DEVNULL, text=True)
    try:
        url = view.stdout.readline() if view.stdout else ""
        assert url.startswith("http://127.0.0.1:"), f"{page}: `{command}` printed {url!r}: {view.stderr}"
        view.send_signal(signal.SIGINT)
        _, stderr = view.communicate(timeout=_TIMEOUT)
    finally:
        if view.poll() is None:
            view.kill()
            view.communicate()
    assert view.returncode == 130, f"{page}: `{command}` exited {view.returncode} on Ctrl-C, not 130:\n{stderr}"


@pytest.mark.parametrize("page", PAGES_WITH_COMMANDS)
def test_shell_commands_run(page, tmp_path, capsys):
    for name in ("psm-ik", "psm-id", "psm-urdf", "psm-mjcf", "psm-view", "psm-identify", "psm-log"):
        assert shutil.which(name, path=str(BIN)), f"{name} is not installed in {BIN}"
    folder, commands = tmp_path, _commands(page)
    env = _prepare(folder, commands)
    for command in commands:
        if _live_view(command):
            _run_live_view(page, command, folder, env)
            continue
        expected = int(_EXIT.search(command).group(1)) if _EXIT.search(command) else 0
        run = subprocess.run(["bash", "-c", command], cwd=folder, env=env, capture_output=True, text=True,
                             timeout=_TIMEOUT, stdin=subprocess.DEVNULL)
        assert run.returncode == expected, (f"{page}: `{command}` exited {run.returncode}, not {expected}:\n"
                                            f"{run.stdout[-2000:]}\n{run.stderr[-2000:]}")
        printed = _PRINTS.match(command)
        if printed:
            assert run.stdout.strip() == printed.group(1), f"{page}: `{command}` printed {run.stdout!r}"
        for output in _outputs(command):
            assert (folder / output).exists(), f"{page}: `{command}` exited {expected} without writing {output}"


def test_the_blocks_not_run_are_few_and_say_why():
    skipped = [(page, reason) for page in PAGES for reason, _ in _blocks(page) if reason is not None]
    assert all(len(reason) > 20 for _, reason in skipped), skipped
    assert len(skipped) <= 5, skipped  # a window, ROS, the report rewrite, two half-hour benchmarks
    assert len(PAGES_WITH_COMMANDS) >= 10, PAGES_WITH_COMMANDS


def test_the_commands_are_read_as_a_shell_reads_them():
    """The splitting itself, on a block written for it: continuations, a quoted newline, a console."""
    source = 'a -o x.csv \\\n   --flag 1   # exit 3\nb "one\ntwo" && c\n\n'
    assert _logical_lines(source) == ["a -o x.csv    --flag 1   # exit 3", 'b "one\ntwo" && c']
    assert _outputs("psm-ik crown -o j.csv && psm-id j.csv --output 't.csv'  # -o no.csv") == ["j.csv", "t.csv"]
    assert int(_EXIT.search("psm-ik crown --preset report        # exit 3, naming").group(1)) == 3
    assert _PRINTS.match("python -c \"print(m.nq)\"   # 7").group(1) == "7"
    assert _PRINTS.match("psm-urdf -o p.urdf   # 7") is None
