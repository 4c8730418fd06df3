"""The controller's gravity file: its reader and the controller's efforts, against an
independent potential-energy routine (reference.py), and its one-line errors."""

from __future__ import annotations

import json

import pytest

from psm_model.description.parameter_files import load_parameter_set
from psm_model.description.saw_gc import controller_efforts, read_gravity_file
from psm_model.errors import ParameterSetError
from tests.helpers import assert_close
from tests.saw import reference
from tests.saw.support import PITCHES, arm_samples, saw_file


def test_efforts_equal_the_potential_gradient():
    path = saw_file("PSM_Si_physical.json")
    q = arm_samples(10_000, seed=21)
    gradient = reference.arm_gradient(reference.read_rows(path), q)  # efforts = gradient @ a0
    gc = read_gravity_file(path)
    for pitch in PITCHES:
        assert_close(controller_efforts(gc, q, pitch), gradient @ reference.base_acceleration(pitch), atol=1e-9,
                     what=f"controller efforts at mounting pitch {pitch:.4f} rad")


def test_efforts_at_the_issue_configuration():
    # The issue's figures for PSM_Si_physical.json at yaw = pitch = 0, insertion 0.1 m: yaw
    # -0.80 N m and an insertion effort of 6.2 N (magnitude), computed elsewhere.
    efforts = controller_efforts(read_gravity_file(saw_file("PSM_Si_physical.json")), [0.0, 0.0, 0.1])
    assert efforts.shape == (3,)
    assert_close(efforts[0], -0.80, atol=0.005, what="yaw [N m]")
    assert_close(abs(efforts[2]), 6.2, atol=0.05, what="|insertion| [N]")


def test_comments_anywhere_change_nothing(tmp_path):
    source = saw_file("PSM_Si_physical.json")
    rows = reference.read_rows(source)
    rows[0]["name"] = "yaw // not a comment /* nor this */"
    lines = ["/* leading */ // and more", "{ /* a */ \"DH\" // b", ": {\"convention\" /* c */: \"modified\",",
             "\"joints\": [ // rows follow"]
    lines += [json.dumps(row) + ("," if k < 6 else "") + " /* row */ // end" for k, row in enumerate(rows)]
    lines += ["] } } // done", "/* trailing\n over lines */"]
    laden = tmp_path / "laden.json"
    laden.write_text("\n".join(lines))
    q = arm_samples(50, seed=3)
    assert_close(controller_efforts(read_gravity_file(laden), q), controller_efforts(read_gravity_file(source), q),
                 atol=0.0, what="efforts of the comment-laden copy")
    assert read_gravity_file(laden).rows[0].name == rows[0]["name"]


def _rows(path):
    return reference.read_rows(path)


def _document(rows) -> dict:
    return {"DH": {"convention": "modified", "joints": rows}}


def _edit(row: int, **changes):
    def apply(rows):
        rows[row].update(changes)
        return _document(rows)
    return apply


def _drop(row: int, key: str):
    def apply(rows):
        del rows[row][key]
        return _document(rows)
    return apply


BAD_FILES = {
    "six rows": (lambda rows: _document(rows[:6]), "expected exactly 7 DH rows"),
    "millimetres": (_edit(2, A=291.3), "row 3 'pitch1': A = 291.3 is not a length in metres"),
    "degrees": (_edit(0, alpha=90.0), "row 1 'yaw': alpha = 90.0 is not an angle in radians"),
    "grams": (_edit(6, mass=637.0), "row 7 'insertion2': mass = 637.0 is not a mass in kilograms"),
    "huge number": (_edit(0, alpha=10 ** 400), ":8:14: a number of 401 characters"),
    "missing D": (_drop(4, "D"), "row 5 'pitch3': missing 'D'"),
    "mass without centre": (_drop(2, "cy"), "row 3 'pitch1': a row with mass 1.005 kg needs cx, cy, cz"),
    "text for a number": (_edit(3, theta="1.83"), "row 4 'pitch2': theta must be a number"),
    "wrong type": (_edit(5, type="revolute"), "row 6 'insertion1': type must be 'prismatic'"),
    "negative mass": (_edit(0, mass=-1.0), "row 1 'yaw': mass must not be negative"),
    "unknown key": (_edit(0, masse=1.0), "row 1 'yaw': unknown key 'masse'"),
    "standard DH": (lambda rows: {"DH": {"convention": "standard", "joints": rows}}, "DH convention must be 'modified'"),
    "not a gravity file": (lambda rows: {"joints": rows}, "not a gravity file"),
    "unknown top-level key": (lambda rows: {"DH": {"convention": "modified", "joints": rows}, "DHH": 1},
                              "unknown top-level key 'DHH'"),
    "unknown DH key": (lambda rows: {"DH": {"convention": "modified", "joints": rows, "joint": []}},
                       "unknown key DH.'joint'"),
    "misspelt mode": (_edit(1, mode="pasive"), "row 2 'intermediate yaw': mode must be 'passive'"),
    "active row 2": (_edit(1, mode="active"), "row 2 'intermediate yaw': mode must be 'passive'"),
    "passive row 3": (_edit(2, mode="passive"), "row 3 'pitch1': mode must be 'active'"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_bad_files_give_one_line(case, tmp_path):
    build, fragment = BAD_FILES[case]
    path = tmp_path / "bad.json"
    path.write_text("// a controller file\n" + json.dumps(build(_rows(saw_file("PSM_Si_physical.json"))), indent=1))
    with pytest.raises(ParameterSetError) as error:
        load_parameter_set(path, arm="si")
    message = str(error.value)
    assert "\n" not in message and str(path) in message and fragment in message, message


@pytest.mark.parametrize("text, fragment", [
    ('{"DH": {"convention": "modified", "joints": [}', ":1:"),           # not JSON: line and column
    ('/* never closed\n{"DH": {}}', "never closed"),
    ('{"DH": {"convention": "modified", "convention": "modified"}}', "duplicate key"),
    ('{"DH": {"convention": "modified", "joints": [NaN]}}', ":1:46: NaN is not a number"),
    ('{"DH": {"convention": "modified",\n "joints": [1' + "0" * 5000 + ']}}', ":2:13: a number of 5,001 characters"),
    ('{"DH": {"convention": "modified",\n "joints": [-Infinity]}}', ":2:13: -Infinity is not a number"),
    ("[" * 100_000 + "]" * 100_000, "not a gravity file"),                # nested past any use
    ('{"DH": ' + "[" * 100_000 + "]" * 100_000 + "}", "JSON nested too deeply"),
])
def test_unreadable_files_give_one_line(text, fragment, tmp_path):
    path = tmp_path / "broken.json"
    path.write_text(text)
    with pytest.raises(ParameterSetError) as error:
        read_gravity_file(path)
    message = str(error.value)
    assert "\n" not in message and str(path) in message and fragment in message, message


def test_command_line_refuses_a_bad_file(tmp_path, capsys):
    from psm_model.cli.urdf import main

    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(_document(_rows(saw_file("PSM_Si_physical.json"))[:6])))
    output = tmp_path / "psm.urdf"
    code = main(["--params", str(bad), "--arm", "si", "-o", str(output)])
    err = capsys.readouterr().err
    assert code == 2 and not output.exists()
    assert len(err.strip().splitlines()) == 1 and "expected exactly 7 DH rows" in err and "Traceback" not in err
