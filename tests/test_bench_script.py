"""scripts/bench.py: ``--quick --json`` writes every figure of issue 7 and its own cross-checks.

Speed is never asserted here (the machine is shared and noisy): only that each figure is
present, positive and finite, that the cross-checks the benchmark makes while setting up
(psm-id against ``pin.rneaInParallel``, poe against Pinocchio, IK answers through FK) hold to
stated tolerances, and that the script behaves as a command (quiet when piped, atomic output,
one-line errors).
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[1]
SCRIPT = REPO_ROOT / "scripts" / "bench.py"

#: The keys issue 7 item 1 and issue 5 ask for, in microseconds.
REQUIRED = (
    "fk_pinocchio_us", "fk_poe_us", "jacobian_pinocchio_us", "jacobian_poe_us",
    "rnea_pinocchio_us", "rne_poe_us", "crba_pinocchio_us", "mass_matrix_poe_us",
    "id_batch_pinocchio_us_per_sample", "id_batch_poe_us_per_sample",
    "ik_closed_form_us_per_pose", "ik_closed_form_batch_us_per_pose", "ik_iterative_us_per_pose",
    "rnea_in_parallel_us_per_sample",
)

pytestmark = pytest.mark.skipif(not SCRIPT.is_file(), reason="scripts/bench.py not present (not a source checkout)")


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    """One ``--quick --json`` run with stderr piped: (completed process, document, output folder)."""
    folder = tmp_path_factory.mktemp("bench")
    output = folder / "bench.json"
    done = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--json", str(output)],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"bench.py failed (exit {done.returncode}):\n{done.stderr}"
    return done, json.loads(output.read_text()), folder


def test_every_required_key_is_a_positive_finite_time(quick_run):
    _, document, _ = quick_run
    missing = [key for key in REQUIRED if key not in document]
    assert not missing, f"missing keys: {missing}"
    bad = {key: document[key] for key in REQUIRED
           if not (isinstance(document[key], (int, float)) and math.isfinite(document[key]) and document[key] > 0)}
    assert not bad, f"not positive finite numbers: {bad}"


def test_machine_ratios_and_targets_are_recorded(quick_run):
    _, document, _ = quick_run
    machine = document["machine"]
    for key in ("cpu", "logical_cpus", "python", "numpy", "pinocchio", "date_utc"):
        assert machine.get(key), f"machine description lacks {key}: {machine}"
    assert document["settings"]["quick"] is True
    ratios = document["ratios"]
    # a ratio is the quotient of the two figures it names
    expected = document["id_batch_pinocchio_us_per_sample"] / document["rnea_in_parallel_us_per_sample"]
    assert ratios["id_batch_pinocchio_over_rnea_in_parallel"] == pytest.approx(expected, rel=1e-12)
    expected = document["rne_poe_us"] / document["rnea_pinocchio_us"]
    assert ratios["rne_poe_over_pinocchio"] == pytest.approx(expected, rel=1e-12)
    issue5 = [t for text, t in document["targets"].items() if text.startswith("issue 5")]
    assert len(issue5) == 2 and all(isinstance(t["met"], bool) for t in issue5), document["targets"]


def test_the_timed_computations_agree_with_their_references(quick_run):
    """What is timed is also right: psm-id equals rneaInParallel, poe equals Pinocchio, IK passes FK."""
    _, document, _ = quick_run
    checks = document["checks"]
    assert checks["id_batch_pinocchio_vs_rnea_in_parallel_max_abs"] <= 1e-12, checks
    assert checks["id_batch_poe_vs_pinocchio_max_relative"] <= 1e-8, checks
    assert checks["single_call_poe_vs_pinocchio_max_abs"] <= 1e-9, checks
    for key in ("ik_closed_form_batch_residual_m_rad", "ik_closed_form_single_residual_m_rad"):
        position, orientation = checks[key]
        assert position <= 1e-10 and orientation <= 1e-10, (key, checks[key])
    position, orientation = checks["ik_iterative_residual_m_rad"]
    assert position <= 1e-8 and orientation <= 1e-8, checks
    if "rtb_ik_LM_residual_m_rad" in checks:  # roboticstoolbox installed: its anchors are checked too
        assert checks["rtb_arm_fk_vs_pinocchio_max_abs"] <= 1e-12, checks
        assert checks["rtb_rne_vs_pinocchio_simplified_max_relative"] <= 1e-9, checks
        position, orientation = checks["rtb_ik_LM_residual_m_rad"]  # the anchor solves the same problem
        assert position <= 1e-9 and orientation <= 1e-9, checks


def test_quiet_when_piped_and_the_output_written_atomically(quick_run):
    done, _, folder = quick_run
    assert done.stderr == "", f"progress or warnings on a piped stderr:\n{done.stderr}"
    assert "rnea_in_parallel_us_per_sample" in done.stdout  # the table names the keys
    assert sorted(p.name for p in folder.iterdir()) == ["bench.json"], "temporary files left behind"


def test_a_json_path_in_a_missing_folder_is_one_line_and_exit_2(tmp_path):
    target = tmp_path / "no_such_folder" / "b.json"
    done = subprocess.run([sys.executable, str(SCRIPT), "--quick", "--json", str(target)],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2, done
    assert done.stderr.count("\n") == 1 and "no_such_folder" in done.stderr and "Traceback" not in done.stderr
    assert not target.parent.exists()
