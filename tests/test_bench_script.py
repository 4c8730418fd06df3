"""scripts/bench.py --check: every figure written, the single-call overheads shown, what is timed checked.

Speed is never asserted here (the machine is shared and noisy): only that each figure is
present, positive and finite, that the single-call table shows each call's ratio to the bare
Pinocchio call, that the cross-checks the benchmark makes while setting up (psm-id against
``pin.rneaInParallel``, PoeModel and PsmModel against the bare calls, IK answers through FK)
hold to the tolerances the script states, and that the script behaves as a command (quiet
when piped, atomic output, one-line errors).
"""

from __future__ import annotations

import json
import math
import re
import statistics
import subprocess
import sys

import pytest

from conftest import REPO_ROOT
from helpers import assert_progress_only

SCRIPT = REPO_ROOT / "scripts" / "bench.py"
#: The single calls of the overhead table, and the figures every run must write [us].
CALLS = ("FK", "frame Jacobian", "RNEA", "mass matrix", "gravity")
#: Each single call's PsmModel and bare figures, as the table's rows give them.
PAIRS = tuple(zip(CALLS, ("fk_pinocchio_us", "jacobian_pinocchio_us", "rnea_pinocchio_us", "crba_pinocchio_us",
                          "gravity_pinocchio_us"),
                  ("fk_pinocchio_raw_us", "jacobian_pinocchio_raw_us", "rnea_pinocchio_raw_us", "crba_pinocchio_raw_us",
                   "gravity_pinocchio_raw_us")))
REQUIRED = (
    "fk_pinocchio_us", "fk_poe_us", "fk_pinocchio_raw_us", "fk_pinocchio_se3_us", "jacobian_pinocchio_us", "jacobian_poe_us",
    "jacobian_pinocchio_raw_us", "rnea_pinocchio_us", "rne_poe_us", "rnea_pinocchio_raw_us", "crba_pinocchio_us",
    "mass_matrix_poe_us", "crba_pinocchio_raw_us", "gravity_pinocchio_us", "gravity_poe_us",
    "gravity_pinocchio_raw_us", "id_batch_pinocchio_us_per_sample", "id_batch_poe_us_per_sample",
    "ik_closed_form_us_per_pose", "ik_closed_form_batch_us_per_pose", "ik_iterative_us_per_pose",
    "rnea_in_parallel_us_per_sample",
)

pytestmark = pytest.mark.skipif(not SCRIPT.is_file(), reason="scripts/bench.py not present (not a source checkout)")


@pytest.fixture(scope="module")
def check_run(tmp_path_factory):
    """One ``--check --json`` run with stderr piped: (completed process, document, output folder)."""
    folder = tmp_path_factory.mktemp("bench")
    output = folder / "bench.json"
    done = subprocess.run([sys.executable, str(SCRIPT), "--check", "--json", str(output)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"bench.py failed (exit {done.returncode}):\n{done.stdout[-2000:]}\n{done.stderr}"
    return done, json.loads(output.read_text()), folder


def test_every_required_key_is_a_positive_finite_time(check_run):
    _, document, _ = check_run
    missing = [key for key in REQUIRED if key not in document]
    assert not missing, f"missing keys: {missing}"
    bad = {key: document[key] for key in REQUIRED
           if not (isinstance(document[key], (int, float)) and math.isfinite(document[key]) and document[key] > 0)}
    assert not bad, f"not positive finite numbers: {bad}"


def test_the_single_call_table_shows_each_ratio_to_the_bare_call(check_run):
    done, document, _ = check_run
    lines = done.stdout.splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("single-call overheads"))
    rows = {}
    for line in lines[start + 2:start + 2 + len(CALLS)]:
        name = re.match(r"\s+(\D+?)\s+\d", line).group(1)
        rows[name] = [float(x) for x in re.findall(r"\d+\.\d+", line)]
    assert list(rows) == list(CALLS)
    for bare, wrapper, ratio, _, poe, poe_ratio in rows.values():
        assert ratio == pytest.approx(wrapper / bare, abs=0.01, rel=0.01)
        assert poe_ratio == pytest.approx(poe / bare, abs=0.01, rel=0.01)
    # the rounds' ratio is the median of the per-round quotients, recomputed from the rounds kept,
    # and it is the one each single-call target judges
    rounds = document["rounds_us"]
    for (call, wrapper, raw), row in zip(PAIRS, rows.values()):
        assert len(rounds[wrapper]) == len(rounds[raw]) == document["settings"]["rounds"]
        expected = statistics.median(w / b for w, b in zip(rounds[wrapper], rounds[raw]))
        assert row[3] == pytest.approx(expected, abs=0.01, rel=0.01), call
        key = f"{wrapper[:-3]}_wrapper_over_raw_paired"
        assert document["ratios"][key] == pytest.approx(expected, rel=1e-12), call
        target = next(t for text, t in document["targets"].items() if text.endswith(f"bare pin call: {call}"))
        assert target["ratio"] == key and target["value"] == document["ratios"][key], (call, target)
    # the JSON's ratios are the quotients of the figures they name
    for key, a, b in (("fk_pinocchio_wrapper_over_raw", "fk_pinocchio_us", "fk_pinocchio_raw_us"),
                      ("fk_pinocchio_wrapper_over_se3", "fk_pinocchio_us", "fk_pinocchio_se3_us"),
                      ("gravity_pinocchio_wrapper_over_raw", "gravity_pinocchio_us", "gravity_pinocchio_raw_us"),
                      ("rne_poe_over_raw", "rne_poe_us", "rnea_pinocchio_raw_us"),
                      ("id_batch_pinocchio_over_rnea_in_parallel", "id_batch_pinocchio_us_per_sample",
                       "rnea_in_parallel_us_per_sample")):
        assert document["ratios"][key] == pytest.approx(document[a] / document[b], rel=1e-12)
    single = [t for text, t in document["targets"].items() if text.startswith("PsmModel single call")]
    assert len(single) == len(CALLS) and all(isinstance(t["met"], bool) for t in single), document["targets"]


def test_the_timed_computations_agree_with_their_references(check_run):
    """What is timed is also right, to the tolerances the script states (it exits 1 otherwise)."""
    done, document, _ = check_run
    checks, tolerances = document["checks"], document["check_tolerances"]
    for key in ("single_call_poe_vs_pinocchio_max_abs", "id_batch_pinocchio_vs_rnea_in_parallel_max_abs",
                "id_batch_poe_vs_pinocchio_max_relative", "ik_closed_form_batch_residual_m_rad",
                "ik_closed_form_single_residual_m_rad", "ik_iterative_residual_m_rad"):
        assert key in tolerances and 0 < tolerances[key] <= 1e-8, (key, tolerances)
        values = checks[key] if isinstance(checks[key], list) else [checks[key]]
        assert all(0 <= value <= tolerances[key] for value in values), (key, checks[key])
    assert checks["single_call_pinocchio_vs_bare_max_abs"] <= 1e-12, checks  # the bare calls compute the same
    assert document["checks_failed"] == [] and "every check of what is timed holds" in done.stdout


def test_quiet_when_piped_and_the_output_written_atomically(check_run):
    done, document, folder = check_run
    assert_progress_only(done.stderr, "progress: bench")  # piped: stage lines, no warnings
    assert "rnea_in_parallel_us_per_sample" in done.stdout  # the table names the keys
    assert sorted(p.name for p in folder.iterdir()) == ["bench.json"], "temporary files left behind"
    assert document["settings"]["check"] is True
    for key in ("cpu", "logical_cpus", "python", "numpy", "pinocchio", "date_utc"):
        assert document["machine"].get(key), f"machine description lacks {key}"


def test_single_calls_only(tmp_path):
    output = tmp_path / "single.json"
    done = subprocess.run([sys.executable, str(SCRIPT), "--check", "--single-calls", "--json", str(output)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    document = json.loads(output.read_text())
    timed = {key for key, value in document.items() if isinstance(value, float)}
    assert timed == {key for key in REQUIRED if key.endswith("_us")}, timed
    assert "n/a (not measured in this run" in done.stdout  # the batch and IK targets


def test_bad_options_are_one_line_and_exit_2(tmp_path):
    target = tmp_path / "no_such_folder" / "b.json"
    for args, message in ((["--json", str(target)], "no_such_folder"), (["--rounds", "0"], "--rounds")):
        done = subprocess.run([sys.executable, str(SCRIPT), "--check", *args], capture_output=True, text=True,
                              timeout=120)
        assert done.returncode == 2, done
        assert done.stderr.count("\n") == 1 and message in done.stderr and "Traceback" not in done.stderr
        assert done.stdout == ""
    assert not target.parent.exists()
