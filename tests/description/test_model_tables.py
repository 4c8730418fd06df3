"""The report's S and M tables (psm_model.validation.screw_tables) against the facts file; docs/model.md in step.

The expected screw axes are typed from ../shared/reference/dvrk_psm_facts.md (space frame
rcm_link, q = 0, angular part first): w = (0,-1,0), (-1,0,0), -, (0,0,-1), (-1,0,0), (0,-1,0);
insertion v = (0,0,-1); wrist_pitch v = (0,-0.0156,0); wrist_yaw v = (0.0065,0,0); the jaw
turns about the wrist-yaw axis; a rotation about the tip z axis is w = (0,0,-1), v = 0.
"""

import subprocess
import sys

import numpy as np
import pytest

from dh_reference import TIP_HOME_POSITION, TIP_HOME_ROTATION
from helpers import assert_close

EXPECTED_S = np.array([
    # yaw pitch insertion roll wrist_pitch wrist_yaw jaw
    [0, -1, 0, 0, -1, 0, 0],
    [-1, 0, 0, 0, 0, -1, -1],
    [0, 0, 0, -1, 0, 0, 0],
    [0, 0, 0, 0, 0, 0.0065, 0.0065],
    [0, 0, 0, 0, -0.0156, 0, 0],
    [0, 0, -1, 0, 0, 0, 0],
], dtype=float)


@pytest.fixture(scope="module")
def script():
    """The library module scripts/model_tables.py prints from."""
    from psm_model.validation import screw_tables

    return screw_tables


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_screws_and_home_pose(script, psm_loader, model):
    psm = psm_loader(model, "400006")
    assert_close(script.space_screws(psm), EXPECTED_S, atol=1e-12, what=f"{model} space screws at q = 0")
    assert_close(script.tip_z_screw(psm), [0, 0, -1, 0, 0, 0], atol=1e-12, what="tip z screw")
    home = psm.forward_kinematics(np.zeros(7))
    assert_close(home[:3, :3], TIP_HOME_ROTATION, atol=1e-12, what="M rotation")
    assert_close(home[:3, 3], TIP_HOME_POSITION, atol=1e-12, what="M position")


def test_screws_generate_the_forward_kinematics(script, full_psm, rng):
    """Product of exponentials with the script's S and M reproduces FK (the tip; jaw excluded,
    as it does not move the tip) -- so the S table is right as a whole, not entry by entry."""
    from scipy.linalg import expm

    S = script.space_screws(full_psm)
    home = full_psm.forward_kinematics(np.zeros(7))
    for q in full_psm.random_configuration(rng, 20):
        pose = np.eye(4)
        for i in range(6):
            w, v = S[:3, i], S[3:, i]
            twist = np.zeros((4, 4))
            twist[:3, :3] = [[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]
            twist[:3, 3] = v
            pose = pose @ expm(twist * q[i])
        assert_close(pose @ home, full_psm.forward_kinematics(q), atol=1e-9, what="PoE with S, M vs FK")


def test_full_and_simplified_tables_are_identical(script):
    full = script.tables("full").splitlines()[1:]
    simplified = script.tables("simplified").splitlines()[1:]
    assert full == simplified


def test_docs_hold_the_script_output(repo_root):
    docs = repo_root / "docs" / "model.md"
    script = repo_root / "scripts" / "model_tables.py"
    if not docs.is_file() or not script.is_file():
        pytest.skip("docs/model.md or scripts/model_tables.py not present (not a source checkout)")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, check=True, timeout=120)
    assert done.stdout.strip() in docs.read_text(), "docs/model.md is out of date: paste scripts/model_tables.py's output"
    done = subprocess.run([sys.executable, str(script), "--check"], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout == "" and done.stderr == "", done
    done = subprocess.run([sys.executable, str(script), "--check", "--tool", "420006"], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 1 and done.stderr.count("\n") == 1 and "docs/model.md" in done.stderr, done
