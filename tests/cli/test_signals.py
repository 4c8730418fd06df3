"""SIGTERM and SIGHUP stop a command like SIGINT: temporary files removed, old outputs intact.

In-process tests send the signal to this process while a command holds a staged temporary
file (the command's handler turns it into an exception, which the test's main catches like
any command would); one test signals the installed console script mid-run.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from psm_model.cli._common import OutputSet, report_errors
from psm_model.cli._launch import launch
from psm_model.constants import PSM_JOINTS
from psm_model.io import write_csv


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP, signal.SIGINT])
def test_a_stop_signal_during_a_write_removes_the_temporary_file(tmp_path, capsys, signum):
    out = tmp_path / "out.csv"
    out.write_text("old\n")
    seen = []

    @report_errors("psm-x")
    def main(argv=None):
        with OutputSet() as outputs:
            outputs.add(out, b"new\n" * 1000, "-o")
            seen.extend(os.listdir(tmp_path))
            os.kill(os.getpid(), signum)
            time.sleep(5)  # interrupted by the handler's exception
            outputs.commit()
        return 0

    before = signal.getsignal(signum)
    code = main([])
    assert code == (130 if signum == signal.SIGINT else 128 + signum)
    assert len(seen) == 2  # out.csv and its temporary file existed during the write
    assert os.listdir(tmp_path) == ["out.csv"] and out.read_text() == "old\n"
    err = capsys.readouterr().err
    name = signal.Signals(signum).name
    assert err == ("psm-x: interrupted\n" if signum == signal.SIGINT else f"psm-x: stopped by {name}\n")
    assert signal.getsignal(signum) == before  # the command's handler is gone again


def test_an_ignored_sighup_stays_ignored(tmp_path):
    previous = signal.signal(signal.SIGHUP, signal.SIG_IGN)
    try:
        @report_errors("psm-x")
        def main(argv=None):
            return 0 if signal.getsignal(signal.SIGHUP) is signal.SIG_IGN else 1

        assert main([]) == 0  # nohup psm-id ...: a hang-up does not stop it
    finally:
        signal.signal(signal.SIGHUP, previous)


def test_sigterm_stops_the_installed_script_cleanly(tmp_path):
    t = np.linspace(0.0, 60.0, 6001)
    q = np.zeros((len(t), 7))
    q[:, 0] = 0.3 * np.sin(t)
    q[:, 2] = 0.12
    joints = tmp_path / "j.csv"
    write_csv(joints, ["t", *PSM_JOINTS], np.column_stack([t, q]))
    old = {name: f"old {name}\n" for name in ("tau.csv", "r.json")}
    for name, text in old.items():
        (tmp_path / name).write_text(text)
    script = str(Path(sys.executable).with_name("psm-id"))
    process = subprocess.Popen([script, str(joints), "-o", str(tmp_path / "tau.csv"), "--simulate",
                                str(tmp_path / "r.json"), "--engine", "model", "--step", "0.0005"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
    # readiness: the first progress line of the simulation (stage lines go to a piped stderr), far
    # from done (about 240,000 RK4 steps); the lines before it are kept for the assertion below
    seen = []
    for line in process.stderr:
        seen.append(line)
        if line.startswith("psm-id: progress: simulating"):
            break
    assert seen and seen[-1].startswith("psm-id: progress: simulating"), seen
    process.send_signal(signal.SIGTERM)
    out, err = process.communicate(timeout=120)
    err = "".join(seen) + err
    assert process.returncode == 143, (out, err)
    assert err.splitlines()[-1] == "psm-id: stopped by SIGTERM", err
    assert "Traceback" not in err
    assert sorted(os.listdir(tmp_path)) == ["j.csv", "r.json", "tau.csv"]
    assert all((tmp_path / name).read_text() == text for name, text in old.items())


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP])
def test_a_stop_signal_while_the_command_is_still_importing_is_a_clean_stop(tmp_path, capsys, monkeypatch, signum):
    # the launcher's handlers are in place before the command's module is imported: a module whose
    # import is interrupted by the signal (as the heavy imports of a real command can be) stops cleanly
    (tmp_path / "slow_command.py").write_text(textwrap.dedent(f"""
        import os
        os.kill(os.getpid(), {int(signum)})
        raise SystemExit("the signal did not stop the import")

        def main(argv=None):
            return 0
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    before = signal.getsignal(signum)
    code = launch("psm-x", "slow_command", [])
    assert code == 128 + signum
    assert capsys.readouterr().err == f"psm-x: stopped by {signal.Signals(signum).name}\n"
    assert signal.getsignal(signum) == before


def test_the_launcher_runs_the_command_and_returns_its_code(tmp_path, monkeypatch):
    (tmp_path / "quick_command.py").write_text("def main(argv=None):\n    return 3 if argv == ['x'] else 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert launch("psm-x", "quick_command", ["x"]) == 3


def test_the_console_scripts_import_no_heavy_module_before_their_handlers():
    # what the launcher's own import pulls in: the standard library and psm_model's light inits only
    code = ("import sys; import psm_model.cli._launch; "
            "print(','.join(sorted(m for m in sys.modules if m.split('.')[0] in ('numpy', 'pinocchio', 'scipy'))))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60, check=True)
    assert result.stdout.strip() == ""
