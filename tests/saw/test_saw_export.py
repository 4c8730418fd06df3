"""psm-identify export --saw-gc: the written file, evaluated by the independent routine
(reference.py) from its own text, gives psm-model's gravity efforts."""

from __future__ import annotations

import json

import numpy as np
import pytest

import psm_model
from psm_model.cli.identify import main
from psm_model.description.mounting import mounting_gravity
from tests.helpers import assert_close
from tests.saw import reference
from tests.saw.support import PITCHES, arm_samples, saw_file
from tests.saw.test_saw_params import LIMITS


def _export(tmp_path, capsys, *argv):
    code = main(["export", *map(str, argv)])
    return code, capsys.readouterr()


@pytest.mark.parametrize("params, arm, model, count", [("wpi2018", "si", "full", 10_000),
                                                        ("rbe501", "classic", "full", 2_000),
                                                        ("wpi2018", "classic", "simplified", 2_000)])
def test_exported_file_gives_psm_models_gravity(params, arm, model, count, tmp_path, capsys):
    output = tmp_path / "PSM_gc.json"
    code, out = _export(tmp_path, capsys, params, "--saw-gc", "--arm", arm, "--model", model,
                        "--mounting-pitch", "-0.7854", "-o", output)
    assert code == 0, out.err
    assert '"kinematic_gc": "kinematic/PSM_gc.json",' in out.out and '"mounting_pitch": -0.7854' in out.out
    rows = reference.read_rows(output)
    assert len(rows) == 7 and [r["type"] for r in rows] == ["revolute"] * 5 + ["prismatic"] * 2
    q = arm_samples(count, seed=11, lower=LIMITS[arm][0], upper=LIMITS[arm][1])
    gradient = reference.arm_gradient(rows, q)
    psm = psm_model.load_model(model, params=params, arm=arm)
    for pitch in PITCHES:
        psm.gravity = mounting_gravity(pitch)
        assert_close(gradient @ reference.base_acceleration(pitch), psm.gravity_torque(q)[:, :3], atol=1e-9,
                     what=f"controller on the exported file vs psm-model, mounting pitch {pitch:.4f} rad")


def test_inertias_as_cisst_reads_them(tmp_path, capsys):
    # cisst: e1 = (x1, x2, x3), e2 = (y1, ...), e3 = (z1, ...) the columns of V, the tensor
    # V^T D V. Its moments must be the set's link inertia's (a rotation keeps them).
    output = tmp_path / "gc.json"
    assert _export(tmp_path, capsys, "wpi2018", "--saw-gc", "-o", output)[0] == 0
    rows = reference.read_rows(output)
    links = psm_model.load_parameter_set("wpi2018").links
    for row, link in ((rows[0], "yaw_link"), (rows[2], "pitch_link"), (rows[6], "insertion_link")):
        V = np.array([[row[f"{c}{i}"] for c in "xyz"] for i in (1, 2, 3)])
        tensor = V.T @ np.diag([row["Ixx"], row["Iyy"], row["Izz"]]) @ V
        assert_close(V.T @ V, np.eye(3), atol=1e-12, what=f"{row['name']} axes orthonormal")
        assert_close(np.linalg.eigvalsh(tensor), np.linalg.eigvalsh(links[link].inertia), atol=1e-12,
                     what=f"{row['name']} principal moments")


def test_round_trip_through_the_controller_file(tmp_path, capsys):
    # controller file -> psm-model set -> controller file: the second file's efforts are the
    # first's to the first file's own rounding (1.9e-5 N m, see test_saw_params).
    source = saw_file("PSM_Si_physical.json")
    output = tmp_path / "again.json"
    code, out = _export(tmp_path, capsys, source, "--saw-gc", "--arm", "si", "-o", output)
    assert code == 0, out.err
    q = arm_samples(500, seed=12)
    first = reference.controller_efforts(reference.read_rows(source), q, -0.7854)
    second = reference.controller_efforts(reference.read_rows(output), q, -0.7854)
    assert_close(second, first, atol=1e-4, what="round trip")


@pytest.mark.parametrize("argv, fragment", [
    (["nope", "--saw-gc"], "unknown parameter set 'nope'"),
    (["wpi2018"], "the following arguments are required: --saw-gc"),
    (["wpi2018", "--saw-gc", "--arm", "other"], "invalid choice: 'other'"),
    (["wpi2018", "--saw-gc", "--mounting-pitch", "nan"], "not finite"),
])
def test_bad_export_arguments(argv, fragment, tmp_path, capsys):
    output = tmp_path / "gc.json"
    try:
        code = main(["export", *argv, "-o", str(output)])
    except SystemExit as exit_:
        code = exit_.code
    err = capsys.readouterr().err
    assert code == 2 and not output.exists() and fragment in err and "Traceback" not in err, err
    assert len(err.strip().splitlines()) == 1


def test_export_into_a_missing_folder_writes_nothing(tmp_path, capsys):
    output = tmp_path / "missing" / "gc.json"
    code, out = _export(tmp_path, capsys, "wpi2018", "--saw-gc", "-o", output)
    assert code != 0 and not output.exists() and "Traceback" not in out.err
    assert len(out.err.strip().splitlines()) == 1 and "missing" in out.err


def test_written_file_is_plain_json_after_its_comment(tmp_path, capsys):
    output = tmp_path / "gc.json"
    assert _export(tmp_path, capsys, "rbe501", "--saw-gc", "-o", output)[0] == 0
    text = output.read_text()
    assert text.startswith("/*") and "kinematic_gc" in text.split("*/")[0]
    document = json.loads(text.split("*/", 1)[1])
    assert document["DH"]["convention"] == "modified" and len(document["DH"]["joints"]) == 7
