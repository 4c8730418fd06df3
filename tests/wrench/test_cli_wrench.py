"""psm-wrench: a synthetic recording through each command, and bad inputs one line each."""

from __future__ import annotations

import json

import numpy as np
import pytest

import psm_model
from psm_model.cli.wrench import main
from psm_model.constants import PSM_JOINTS


def _write(path, t, q, tau, efforts=True):
    header = ["t", *PSM_JOINTS] + ([f"{j}_effort" for j in PSM_JOINTS] if efforts else [])
    data = np.column_stack([t, q, tau] if efforts else [t, q])
    path.write_text(",".join(header) + "\n" + "\n".join(",".join(f"{x:.17g}" for x in row) for row in data) + "\n")
    return path


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    """1400 samples at 200 Hz of the model's own efforts (free space)."""
    arm = psm_model.load_model("simplified", params="wpi2018")
    t = np.arange(1400) / 200.0
    w = 2 * np.pi * np.array([0.3, 0.4, 0.35, 0.5, 0.45, 0.55, 0.25])
    amp = np.array([0.3, 0.2, 0.03, 0.4, 0.3, 0.3, 0.2])
    q = np.array([0.1, 0.1, 0.13, 0.2, 0.1, -0.1, 0.4]) + amp * np.sin(w * t[:, None])
    v, a = amp * w * np.cos(w * t[:, None]), -amp * w ** 2 * np.sin(w * t[:, None])
    tau = np.asarray(arm.rnea(q, v, a)) + arm.variant.parameter_set.actuation.model_effort(arm, q, v, a, t)
    folder = tmp_path_factory.mktemp("rec")
    return _write(folder / "free.csv", t, q, tau), folder


def test_estimate_calibrate_payload_run(recording, capsys):
    path, folder = recording
    assert main(["calibrate", str(path), "-o", str(folder / "bands.yaml")]) == 0
    assert main(["estimate", str(path), "--bands", str(folder / "bands.yaml"), "-o", str(folder / "w.csv")]) == 0
    rows = np.genfromtxt(folder / "w.csv", delimiter=",", names=True)
    assert rows.dtype.names == ("t", "fx", "fy", "fz", "tx", "ty", "tz", "grip", "sigma_min", "observable", "contact")
    assert len(rows) == 1400
    assert main(["payload", str(path), "--link", "pitch_link", "--at", "0", "0", "0.535",
                 "--json", str(folder / "p.json")]) == 0
    report = json.loads((folder / "p.json").read_text())
    assert abs(report["mass_kg"]) < 0.01 and report["uncertainty_kg"] >= 0  # no load on the model's own efforts


@pytest.mark.parametrize("case, expected", [
    ("no-efforts", "effort"),
    ("empty", "free.csv"),
    ("frame", "unknown frame 'nowhere'"),
    ("link", "unknown frame 'spar'"),
])
def test_bad_input_is_one_line(recording, tmp_path, capsys, case, expected):
    path, _ = recording
    out = tmp_path / "w.csv"
    if case == "no-efforts":
        _write(tmp_path / "free.csv", np.arange(5) / 200.0, np.zeros((5, 7)), None, efforts=False)
        argv = ["estimate", str(tmp_path / "free.csv"), "-o", str(out)]
    elif case == "empty":
        (tmp_path / "free.csv").write_text(",".join(["t", *PSM_JOINTS] + [f"{j}_effort" for j in PSM_JOINTS]) + "\n")
        argv = ["estimate", str(tmp_path / "free.csv"), "-o", str(out)]
    elif case == "frame":
        argv = ["estimate", str(path), "--frame", "nowhere", "-o", str(out)]
    else:
        argv = ["payload", str(path), "--link", "spar", "--at", "0", "0", "0.5", "--json", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0] and "Traceback" not in err[0], err
    assert not out.exists()


def test_a_singular_pose_is_flagged_with_one_warning_line(tmp_path, capsys):
    """The tool at the RCM (insertion 0): lateral forces unseen; the rows say observable = 0."""
    arm = psm_model.load_model("simplified", params="wpi2018")
    t = np.arange(50) / 200.0
    q = np.tile([0.1, 0.2, 0.0, 0.3, 0.0, 0.0, 0.3], (50, 1))
    tau = np.tile(np.asarray(arm.gravity_torque(q[0])), (50, 1))
    path = _write(tmp_path / "rcm.csv", t, q, tau)
    assert main(["estimate", str(path), "-o", str(tmp_path / "w.csv")]) == 0
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "50 of 50 samples not observable" in err[0], err
    rows = np.genfromtxt(tmp_path / "w.csv", delimiter=",", names=True)
    assert not rows["observable"].any()


@pytest.mark.parametrize("text, expected", [
    ("axes: {fx: {center: 0, band: 1}}\n", "bands.axes.fy: missing"),
    ("release: 0.5\naxes: [1, 2]\n", "expected a mapping with 'axes'"),
    ("axes: {fx: {center: 0, band: .nan}}\n", "bands.axes.fx.band: must be a finite number"),
    ("{{{\n", "bands.yaml"),
    ("frame: tool_tip_link\naxes: {}\n", "bands.axes.fx: missing"),
])
def test_a_bad_bands_file_is_one_line(recording, tmp_path, capsys, text, expected):
    path, _ = recording
    bands = tmp_path / "bands.yaml"
    bands.write_text(text)
    out = tmp_path / "w.csv"
    assert main(["estimate", str(path), "--bands", str(bands), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0] and str(bands.name) in err[0], err
    assert not out.exists()


def test_estimate_to_stdout_has_one_row_per_sample(recording, capsys):
    path, _ = recording
    assert main(["estimate", str(path), "--method", "residual"]) == 0
    captured = capsys.readouterr()
    lines = captured.out.strip().splitlines()
    assert lines[0].startswith("t,fx,fy,fz") and len(lines) == 1 + 1400
    assert "force rms" in captured.err  # the summary goes to stderr when the CSV is on stdout


def test_bands_of_another_frame_are_refused(recording, tmp_path, capsys):
    path, _ = recording
    assert main(["calibrate", str(path), "--frame", "tool_tip_link", "-o", str(tmp_path / "b.yaml")]) == 0
    capsys.readouterr()
    assert main(["estimate", str(path), "--bands", str(tmp_path / "b.yaml"), "-o", str(tmp_path / "w.csv")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "learned with frame 'tool_tip_link'" in err[0], err
    assert not (tmp_path / "w.csv").exists()


def test_the_mounting_pitch_is_the_controllers_gravity(tmp_path, capsys):
    """An arm tilted by -0.6 rad, its efforts under that gravity: --mounting-pitch -0.6 sees no wrench
    beyond the observer's lag (as --gravity with the same vector, byte for byte), upright gravity a large one."""
    from psm_model.description.mounting import mounting_gravity

    arm = psm_model.load_model("simplified", params="wpi2018", mounting_pitch=-0.6)
    t = np.arange(600) / 200.0
    q = np.array([0.1, 0.1, 0.13, 0.2, 0.1, -0.1, 0.4]) + 0.2 * np.sin(2 * np.pi * 0.4 * t[:, None])
    v = 0.2 * 2 * np.pi * 0.4 * np.cos(2 * np.pi * 0.4 * t[:, None]) * np.ones(7)
    a = -0.2 * (2 * np.pi * 0.4) ** 2 * np.sin(2 * np.pi * 0.4 * t[:, None]) * np.ones(7)
    tau = np.asarray(arm.rnea(q, v, a)) + arm.variant.parameter_set.actuation.model_effort(arm, q, v, a, t)
    path = _write(tmp_path / "tilted.csv", t, q, tau)
    gravity = [repr(float(g)) for g in mounting_gravity(-0.6)]
    runs = {"pitch": ["--mounting-pitch", "-0.6"], "gravity": ["--gravity", *gravity], "upright": []}
    forces = {}
    for name, options in runs.items():
        assert main(["estimate", str(path), *options, "-o", str(tmp_path / f"{name}.csv")]) == 0
        rows = np.genfromtxt(tmp_path / f"{name}.csv", delimiter=",", names=True)
        forces[name] = np.abs(np.column_stack([rows["fx"], rows["fy"], rows["fz"]]))[100:].max()
    capsys.readouterr()
    assert (tmp_path / "pitch.csv").read_bytes() == (tmp_path / "gravity.csv").read_bytes()
    # the observer's own lag leaves ~0.15 N on this motion; the wrong (upright) gravity ~11 N
    assert forces["pitch"] < 0.5 and forces["upright"] > 20 * forces["pitch"], forces


def test_another_variant_than_the_sets_draws_the_shared_warning(recording, tmp_path, capsys):
    """psm-wrench chooses the variant as psm-id does (cli._params.choose_model): the set's own
    by default, silently; --model full with wpi2018 (identified for simplified) warns once."""
    path, _ = recording
    assert main(["estimate", str(path), "-o", str(tmp_path / "own.csv")]) == 0
    assert "warning" not in capsys.readouterr().err
    assert main(["estimate", str(path), "--model", "full", "-o", str(tmp_path / "full.csv")]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert warnings == ["psm-wrench: warning: the parameter set 'wpi2018' was identified for the simplified variant; "
                        "with --model full its efforts are not the identified arm's"], warnings


@pytest.mark.parametrize("case, expected", [
    ("gap", "psm-wrench takes one stretch of samples, and the recording has 2"),
    ("no-jaw", "missing column 'jaw': psm-wrench needs the jaw"),
])
def test_a_recordings_refusal_names_psm_wrench(recording, tmp_path, capsys, case, expected):
    """Read through the recordings (--start 0: not the plain-CSV path), a gap or a missing jaw
    is refused naming psm-wrench, not psm-identify."""
    path, _ = recording
    rows = np.genfromtxt(path, delimiter=",", skip_header=1)
    t, q, tau = rows[:, 0], rows[:, 1:8], rows[:, 8:15]
    if case == "gap":
        t = t + np.where(np.arange(len(t)) >= 700, 2.0, 0.0)  # a 2 s pause after 3.5 s
        source = _write(tmp_path / "rec.csv", t, q, tau)
    else:
        header = ["t", *PSM_JOINTS[:6], *(f"{j}_effort" for j in PSM_JOINTS[:6])]
        source = tmp_path / "rec.csv"
        source.write_text(",".join(header) + "\n" + "\n".join(",".join(f"{x:.17g}" for x in row) for row in
                                                               np.column_stack([t, q[:, :6], tau[:, :6]])) + "\n")
    out = tmp_path / "w.csv"
    assert main(["estimate", str(source), "--start", "0", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0] and "identif" not in err[0], err
    assert not out.exists()
