"""scripts/reproduce_report.py, run as CI runs it: every output produced, and its numbers sane.

The script runs once (a subprocess, output piped, into a temporary folder). Its summary is
then checked against references that do not come from the script: the modified-DH table of
``psm_model.validation.dh_table`` (home pose and, by central differences, the space screw axes), the
report's own figures typed here (masses, G / 100, lengths, the M67 sign), the closed-form IK
and Pinocchio's centre of mass for the reachability and gravity claims, and the project's
tracking bound (computed torque keeps the tip within 1e-6 m).
"""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO_ROOT
from helpers import assert_close, assert_progress_only, messages
from psm_model.constants import PSM_JOINTS
from psm_model.validation.dh_table import TIP_HOME_POSITION, TIP_HOME_ROTATION, dh_tip

#: The files the script promises (its docstring and docs/report.md).
EXPECTED_FILES = ("fig06_08_crown_ik.png", "crown_report_preset.png", "fig10_efforts_circle_line.png",
                  "fig09_14_simulated_tracking.png", "tables.md", "summary.json")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
#: Committed figures stay small.
PNG_MAX_BYTES = 250_000
JOINTS = PSM_JOINTS
#: The report's section 3.2, as printed: masses [kg] and the G diagonals (x10-scaled model).
REPORT_MASSES = (5, 5, 2, 1, 1, 1, 2)
REPORT_G = ((0.2458, 0.2458, 0.0150), (13.7647, 0.7060, 13.870), (0.09508, 0.2877, 0.2418),
            (1.1920, 1.1920, 0.0009), (0.0008, 0.0028, 0.0028), (0.0002, 0.0002, 0.0002),
            (0.0009, 0.0005, 0.0008))
L_YAW2CTRLPNT = 0.0102


@pytest.fixture(scope="module")
def run(repo_root, tmp_path_factory):
    script = repo_root / "scripts" / "reproduce_report.py"
    if not script.is_file():
        pytest.skip(f"{script} not present (not a source checkout)")
    out = tmp_path_factory.mktemp("report") / "figures"  # does not exist yet: the script creates it
    completed = subprocess.run([sys.executable, str(script), "--out", str(out)], capture_output=True, text=True,
                               timeout=600)
    return completed, out


@pytest.fixture(scope="module")
def summary(run):
    completed, out = run
    assert completed.returncode == 0, completed.stderr
    return json.loads((out / "summary.json").read_text())


@pytest.mark.slow  # about a minute or more on 2 cores: pytest -m 'not slow' skips it
def test_runs_quietly_and_writes_every_file(run):
    completed, out = run
    assert completed.returncode == 0, completed.stderr
    assert_progress_only(completed.stderr, "reproduce_report.py: ")  # piped: stage lines only
    assert completed.stdout.splitlines()[-1].startswith("reproduce_report.py: wrote 6 files to")
    assert sorted(p.name for p in out.iterdir()) == sorted(EXPECTED_FILES)  # no temporary files left
    for name in EXPECTED_FILES:
        payload = (out / name).read_bytes()
        if name.endswith(".png"):
            assert payload.startswith(PNG_SIGNATURE), name
            assert 10_000 < len(payload) < PNG_MAX_BYTES, (name, len(payload))
    from PIL import Image

    for name in EXPECTED_FILES[:4]:
        with Image.open(out / name) as image:
            width, height = image.size
            assert 600 <= width <= 1400 and 300 <= height <= 1200, (name, image.size)


def test_crown_ik_reaches_every_sample(summary):
    crown = summary["crown_default"]
    assert crown["samples"] == 200 and crown["all_reached"] is True
    for name, value in crown["tip_position_residual_max_m"].items():
        assert value < 1e-10, (name, value)  # the iterative tolerance is 1e-11
    for name, value in crown["tip_orientation_residual_max_rad"].items():
        assert value < 1e-10, (name, value)
    assert crown["full_vs_simplified_tip_max_m"] < 1e-12
    assert crown["iterative_vs_closed_form_joint_max"] < 1e-8
    assert crown["iterations_cold_start"]["all_converged"] is True
    assert 1 <= crown["iterations_warm_start"]["mean"] <= crown["iterations_cold_start"]["mean"]
    history = np.array(crown["first_sample_error_history"])
    assert history[-1] < 1e-11 < history[0] and np.all(np.diff(history) < 0)  # Fig. 8 converges


def test_report_crown_unreachable_samples_are_those_the_closed_form_refuses(summary, full_psm):
    from psm_model import ik, trajectory

    preset = summary["crown_report_preset"]
    closed = ik.solve_path(full_psm, trajectory.crown(preset="report"), method="closed-form")
    expected = [int(r) for r in closed.failed_rows]
    assert expected  # the preset does leave the limits
    assert preset["unreachable_samples"] == expected
    assert preset["iterative_unreachable_samples"] == expected
    assert preset["unreachable_runs"] == [[expected[0], expected[-1]]]
    assert preset["unreachable_reasons"] == ["pitch"]
    assert preset["largest_pitch_needed_rad"] > preset["pitch_limit_rad"] == pytest.approx(0.925025, abs=1e-12)
    low, high = preset["unreachable_theta_deg"]
    assert -115 < low < high < -65  # the -y side of the crown, where it rises towards the RCM
    assert preset["iterative_unreachable_position_error_min_m"] > 1e-3  # stalled, not clamped silently
    assert preset["reachable_tip_residual_max_m"] < 1e-12
    printed = preset["printed_equation"]
    assert printed["distance_from_plane_x_eq_y_max_m"] == 0.0
    assert printed["distance_from_cubic_arc_max_m"] < 1e-15


def test_computed_torque_tracks_within_the_bound_and_open_loop_drifts(summary):
    bound = summary["tip_error_bound_m"]
    assert bound == 1e-6
    for name in ("crown", "circle", "line"):
        entry = summary["simulation"][name]
        ct = entry["computed_torque"]
        assert ct["diverged_at_s"] is None
        assert ct["tip_position_error_max_m"] < bound, (name, ct["tip_position_error_max_m"])
        assert ct["tip_orientation_error_max_rad"] < bound, name
        assert max(ct["joint_error_max"].values()) < bound, name
        duration = summary["efforts"][name]["duration_s"]
        assert ct["steps"] == 199 * math.ceil(duration / 199 / 1e-3)  # 200 samples, equal steps of at most 1 ms
        # open loop under gravity: unstable, so it leaves the path, but only after a while
        micrometre, millimetre = (entry[f"feedforward_tip_error_exceeds_{d}_m_at_s"] for d in ("1e-6", "1e-3"))
        assert 0.1 < micrometre < millimetre
    weightless = summary["simulation"]["line_feedforward_gravity_off"]
    assert weightless["tip_position_error_max_m"] < bound


def test_efforts(summary):
    efforts = summary["efforts"]
    for name in ("crown", "circle", "line"):
        entry = efforts[name]
        assert entry["poe_vs_pinocchio_max_relative"] < 1e-8, name
        assert set(entry["peak"]) == set(JOINTS)
        for joint in JOINTS:
            assert 0 <= entry["rms"][joint] <= entry["peak"][joint], (name, joint)
        # the arm joints below pitch are the same bodies in both models
        for joint in ("insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw"):
            assert entry["full_minus_simplified_max"][joint] < 1e-9, (name, joint)
    home = efforts["gravity_at_home"]
    weight = 9.81 * sum(REPORT_MASSES[2:])  # insertion carries links 3..7 (shaft vertical at home)
    assert_close(home["full"]["insertion"], -weight, atol=1e-9, what="insertion gravity effort at home")
    assert_close(home["simplified"]["insertion"], -weight, atol=1e-9, what="insertion gravity effort at home")
    assert abs(home["simplified"]["pitch"]) < 1e-12  # link 2's centre of mass on the pitch axis (the RCM)


def test_full_model_pitch_gravity_is_the_centre_of_mass_gradient(summary, full_psm):
    import pinocchio as pin

    home = np.array(summary["efforts"]["gravity_at_home"]["q"])
    h = 1e-6
    heights = []
    for sign in (1, -1):
        q = home.copy()
        q[1] += sign * h
        heights.append(pin.centerOfMass(full_psm.model, full_psm.data, q)[2])
    total = pin.computeTotalMass(full_psm.model)
    expected = 9.81 * total * (heights[0] - heights[1]) / (2 * h)  # dV/dq, V = m g z_com
    assert_close(summary["efforts"]["gravity_at_home"]["full"]["pitch"], expected, atol=1e-6,
                 what="full-model pitch gravity effort at home")
    assert expected < -1.0  # the parallelogram's translating bars load the pitch joint


def test_tables_against_the_dh_table(summary):
    tables = summary["tables"]
    home = np.array(tables["tip_home_pose"])
    assert_close(home[:3, :3], TIP_HOME_ROTATION, atol=1e-12, what="tip rotation at q = 0")
    assert_close(home[:3, 3], TIP_HOME_POSITION, atol=1e-12, what="tip position at q = 0")
    assert_close(home, dh_tip(np.zeros(6)), atol=1e-12, what="tip pose at q = 0")
    # space screws of the six arm joints: central differences of the DH forward kinematics
    inverse = np.linalg.inv(dh_tip(np.zeros(6)))
    h = 1e-6
    screws = np.array(tables["space_screws_full"])
    for j in range(6):
        step = np.zeros(6)
        step[j] = h
        twist = (dh_tip(step) - dh_tip(-step)) @ inverse / (2 * h)  # [S_j] in rcm_link
        w = np.array([twist[2, 1], twist[0, 2], twist[1, 0]])
        assert_close(screws[:, j], np.concatenate([w, twist[:3, 3]]), atol=1e-8, what=f"screw of {JOINTS[j]}")
    assert_close(screws[:, 6], screws[:, 5], atol=1e-12, what="the jaw turns about the wrist-yaw axis")
    assert tables["space_screws_simplified_minus_full_max"] < 1e-12
    # the report's printed matrices: one typo in 3.1.3's S, none in 3.1.2's
    assert tables["report_3_1_2_S_differences"] == []
    [typo] = tables["report_3_1_3_S_differences"]
    assert (typo["row"], typo["column"], typo["report"]) == ("v_x", "wrist_yaw", 0.065)
    assert_close(typo["model"], 0.0065, atol=1e-12, what="wrist-yaw v_x")
    assert tables["report_3_1_3_M_gap"] < 1e-12
    assert tables["report_3_1_2_M_position_gap_m"] < 1e-12
    assert tables["report_3_1_2_M_rotation_gap"] == pytest.approx(2.0)  # turned by pi about z
    assert tables["report_3_1_2_M_rotation_gap_after_rz_pi"] < 1e-12
    assert_close(tables["report_M7_printed_M67_tip_miss_m"], 2 * L_YAW2CTRLPNT, atol=1e-12,
                 what="M7 miss with the printed M67")
    assert tables["report_M7_corrected_M67_tip_miss_m"] < 1e-12
    assert tables["report_M7_rotation_gap"] < 1e-12


def test_inertias_are_the_reports_over_one_hundred(summary):
    inertias = summary["tables"]["inertias"]
    assert [entry["joint"] for entry in inertias] == list(JOINTS)
    for entry, mass, diagonal in zip(inertias, REPORT_MASSES, REPORT_G):
        assert_close(entry["model_mass_kg"], mass, atol=1e-12, what=f"{entry['joint']} mass")
        assert_close(entry["model_principal_moments_kg_m2"], np.sort(np.array(diagonal) / 100), atol=1e-12,
                     what=f"{entry['joint']} principal moments")


def test_tables_markdown(run):
    _, out = run
    text = (out / "tables.md").read_text()
    assert "| v_x | 0 | 0 | 0 | 0 | 0 | 0.0065 | 0.0065 | 0 |" in text
    assert "| 3.1.3 S | v_x, wrist_yaw | 0.065 | 0.0065 |" in text
    assert "20.4 mm" in text


def test_bad_output_folder_is_one_line_and_exit_2(repo_root, tmp_path):
    script = repo_root / "scripts" / "reproduce_report.py"
    if not script.is_file():
        pytest.skip(f"{script} not present (not a source checkout)")
    blocker = tmp_path / "a_file"
    blocker.write_text("x")
    completed = subprocess.run([sys.executable, str(script), "--out", str(blocker)], capture_output=True,
                               text=True, timeout=120)
    assert completed.returncode == 2
    assert completed.stderr.count("\n") == 1 and "error" in completed.stderr and "a_file" in completed.stderr
    assert "Traceback" not in completed.stderr
    assert blocker.read_text() == "x"


@pytest.mark.slow  # about a minute or more on 2 cores: pytest -m 'not slow' skips it
def test_check_accepts_a_fresh_run_and_names_a_changed_number(run, tmp_path):
    completed, out = run
    script = REPO_ROOT / "scripts" / "reproduce_report.py"
    done = subprocess.run([sys.executable, str(script), "--check", "--out", str(out)], capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0 and "are current" in done.stdout, done
    assert_progress_only(done.stderr, "reproduce_report.py: ")
    stale = tmp_path / "stale"
    stale.mkdir()
    summary = json.loads((out / "summary.json").read_text())
    summary["efforts"]["line"]["peak"]["pitch"] *= 1.001
    (stale / "summary.json").write_text(json.dumps(summary))
    (stale / "tables.md").write_text((out / "tables.md").read_text())
    done = subprocess.run([sys.executable, str(script), "--check", "--out", str(stale)], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 1 and done.stdout == "", done
    assert messages(done.stderr).count("\n") == 1 and "summary.efforts.line.peak.pitch" in done.stderr, done.stderr
    assert sorted(p.name for p in stale.iterdir()) == ["summary.json", "tables.md"]  # nothing written
    # rounding-level figures in tables.md may move; its words may not
    (stale / "summary.json").write_text((out / "summary.json").read_text())
    tables = (out / "tables.md").read_text()
    figure = re.search(r"\| (\d\.\de-1[5-7]) \|", tables).group(1)
    (stale / "tables.md").write_text(tables.replace(figure, "3e-16", 1))
    done = subprocess.run([sys.executable, str(script), "--check", "--out", str(stale)], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    (stale / "tables.md").write_text(tables.replace("| 3.1.3 S |", "| 3.1.4 S |", 1))
    done = subprocess.run([sys.executable, str(script), "--check", "--out", str(stale)], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 1 and "tables.md, line" in done.stderr, done.stderr


def test_pitch_gravity_shares_of_the_parallelogram_bodies(summary):
    # The back and front bars carry their share of link 2's mass at the RCM (link 2's centre of
    # mass) while turning about their pivots A and F, 0.5185 m and 0.4285 m from the RCM along
    # the horizontal (dvrk_model pivots, docs/model.md): a weight on that lever at home.
    home = summary["efforts"]["gravity_at_home"]
    shares = home["full_pitch_by_body"]
    for body, lever in (("back_bar_link", 0.5185), ("front_bar_link", 0.4285)):
        assert_close(shares[body]["pitch_effort_N_m"], -shares[body]["mass_kg"] * 9.81 * lever, atol=1e-9,
                     what=f"{body} gravity on pitch")
    assert_close(sum(s["mass_kg"] for s in shares.values()), sum(REPORT_MASSES), atol=1e-12, what="total mass")
    assert_close(sum(s["pitch_effort_N_m"] for s in shares.values()), home["full"]["pitch"], atol=1e-9,
                 what="sum of the bodies' shares")
    for body in ("carrier_link", "insertion_link", "roll_link", "wrist_pitch_link", "wrist_yaw_link", "jaw_link"):
        assert abs(shares[body]["pitch_effort_N_m"]) < 1e-12, body  # turning about the RCM, centre of mass below it


def test_committed_outputs_and_docs_are_in_step_with_a_fresh_run(summary, repo_root):
    # docs/figures/report is the script's default output, committed; docs/report.md quotes it.
    folder = repo_root / "docs" / "figures" / "report"
    page = repo_root / "docs" / "report.md"
    if not (folder.is_dir() and page.is_file()):
        pytest.skip("docs/ not present (not a source checkout)")
    assert sorted(p.name for p in folder.iterdir()) == sorted(EXPECTED_FILES)
    text = page.read_text()
    for name in EXPECTED_FILES:
        assert f"figures/report/{name}" in text, name
    committed = json.loads((folder / "summary.json").read_text())
    # the deterministic results (not the open-loop divergence, which amplifies rounding)
    for key in ("unreachable_samples", "iterative_unreachable_samples", "unreachable_reasons"):
        assert committed["crown_report_preset"][key] == summary["crown_report_preset"][key], key
    assert committed["tables"]["report_3_1_3_S_differences"] == summary["tables"]["report_3_1_3_S_differences"]
    for name in ("crown", "circle", "line"):
        for joint in JOINTS:
            assert_close(committed["efforts"][name]["peak"][joint], summary["efforts"][name]["peak"][joint],
                         atol=1e-9, rtol=1e-9, what=f"committed {name} {joint} peak effort")
    for joint in JOINTS:
        assert_close(committed["efforts"]["gravity_at_home"]["full"][joint],
                     summary["efforts"]["gravity_at_home"]["full"][joint], atol=1e-9, what=f"committed {joint} gravity")
    # the page quotes the unreachable rows, the M7 miss and the full model's pitch gravity at home
    first, last = summary["crown_report_preset"]["unreachable_runs"][0]
    miss_mm = summary["tables"]["report_M7_printed_M67_tip_miss_m"] * 1000
    pitch = summary["efforts"]["gravity_at_home"]["full"]["pitch"]
    flat = " ".join(text.replace("*", "").split())
    for phrase in (f"samples {first} to {last}", f"{miss_mm:.3g} mm", f"{pitch:.3g} N m"):
        assert phrase in flat, phrase
