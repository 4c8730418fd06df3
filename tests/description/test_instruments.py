"""The instrument catalogue (urdf/instruments.yaml) against the dVRK tool files, and its loader.

The reference is ``../shared/reference/dvrk_instruments.json`` (sawIntuitiveResearchKit's
``share/tool/*.json`` as numbers); tests that need it skip with the reason when it is absent.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers import assert_close
from instrument_reference import SNAKE_PARTS, catalogue_key, exact, tool_files
from psm_model import InvalidChoiceError
from psm_model.description.instruments import available_instruments, get_instrument

def test_every_tool_file_is_catalogued_once():
    files = tool_files()
    assert len(files) == 54
    assert len({entry["part"] for entry in files}) == 49
    assert sorted(catalogue_key(entry) for entry in files) == list(available_instruments())
    standard = [entry for entry in files if not entry["snake_like"]]
    assert len(standard) == 51
    assert {entry["part"] for entry in files if entry["snake_like"]} == SNAKE_PARTS


@pytest.mark.parametrize("index", range(54))
def test_entry_equals_its_tool_file(index):
    """Rows, limits, jaw range, tooltip offset and coupling as in the file; the rounded pi/2 and
    sqrt(1/2) exact (within the file's 4 decimals of the rounded value)."""
    entry = tool_files()[index]
    instrument = get_instrument(catalogue_key(entry))
    assert instrument.part_number == entry["part"]
    assert instrument.name == entry["name"]
    assert instrument.generation == entry["generation"]
    assert instrument.source.endswith("share/tool/" + entry["file"])
    assert instrument.snake_like == entry["snake_like"]
    assert len(instrument.rows) == len(entry["dh_rows_after_insertion"])
    for row, source in zip(instrument.rows, entry["dh_rows_after_insertion"]):
        assert (row.file_joint or row.joint) == source["joint"]
        for name in ("alpha", "theta_offset"):
            assert getattr(row, name) == exact(source[name]), (row.joint, name)
            assert abs(getattr(row, name) - source[name]) < 5e-5
        assert (row.a, row.d) == (source["a"], source["d"])
        assert [row.lower, row.upper] == source["limits"]
    assert list(instrument.jaw_limits) == entry["jaw_limits"]
    assert_close(instrument.tooltip_offset, [[exact(v) for v in r] for r in entry["tooltip_offset"]], atol=0,
                 what="tooltip_offset")
    assert_close(instrument.tooltip_offset, entry["tooltip_offset"], atol=5e-5, what="tooltip_offset vs file")
    assert_close(instrument.coupling, entry["actuator_to_joint_position"], atol=0, what="coupling")


def test_standard_structure_and_offsets():
    """The 51 standard wrists: roll d is 0.4162 (Classic) or 0.4670 (S) except the 5 mm-free
    stapler; a of the wrist-yaw row is 0.0091 .. 0.0112 m, 0 for the stapler 410298."""
    for part in available_instruments():
        instrument = get_instrument(part)
        if instrument.snake_like:
            assert [row.joint for row in instrument.rows] == ["roll", "wrist_pitch", "wrist_yaw", "wrist_yaw2",
                                                              "wrist_pitch2"]
            assert [row.mimic for row in instrument.rows] == [None, None, None, "wrist_yaw", "wrist_pitch"]
            continue
        assert [row.joint for row in instrument.rows] == ["roll", "wrist_pitch", "wrist_yaw"]
        if instrument.part_number == "410298":
            assert instrument.pitch_to_yaw == 0.0
            assert instrument.shaft_length == 0.41557
        else:
            assert 0.0091 <= instrument.pitch_to_yaw <= 0.0112
            assert instrument.shaft_length == (0.4162 if instrument.generation == "Classic" else 0.467)


def test_420006_has_the_s_tool_shaft_and_jaw():
    lnd_s = get_instrument("420006")
    assert lnd_s.shaft_length == 0.467
    assert lnd_s.jaw_limits == (-0.349066, 1.39626)
    assert get_instrument(420006) is lnd_s
    geared = get_instrument("420006-geared")
    assert geared.rows == lnd_s.rows and geared.coupling[0, 0] == 1.5333 and lnd_s.coupling[0, 0] == -1.5632


def test_unknown_part_lists_the_valid_ones():
    with pytest.raises(InvalidChoiceError, match=r"unknown tool '123'; valid choices: 400001, 400003, .*420093"):
        get_instrument("123")


def test_wrist_transform_is_the_product_of_the_rows(rng):
    """Instrument.wrist_transform against the rows written out here (snake rows follow their
    joint): the catalogue's own helper, used by the IK tests, is the DH product."""
    for part in ("400006", "410298", "400117"):
        instrument = get_instrument(part)
        for q in rng.uniform(-1.0, 1.0, size=(5, 3)):
            values = {"roll": q[0], "wrist_pitch": q[1], "wrist_yaw": q[2]}
            pose = np.eye(4)
            for row in instrument.rows:
                theta = values[row.mimic or row.joint] + row.theta_offset
                ca, sa, ct, st = np.cos(row.alpha), np.sin(row.alpha), np.cos(theta), np.sin(theta)
                rot_x = np.array([[1, 0, 0, 0], [0, ca, -sa, 0], [0, sa, ca, 0], [0, 0, 0, 1.0]])
                trans_x = np.eye(4)
                trans_x[0, 3] = row.a
                rot_z = np.array([[ct, -st, 0, 0], [st, ct, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
                trans_z = np.eye(4)
                trans_z[2, 3] = row.d
                pose = pose @ rot_x @ trans_x @ rot_z @ trans_z
            assert_close(instrument.wrist_transform(q), pose, atol=1e-15, what=f"{part} wrist transform")
