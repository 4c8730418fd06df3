"""--params FILE.json: a controller gravity file as a psm-model parameter set, whose gravity
efforts on yaw, pitch and insertion are the controller's (reference.py, independent)."""

from __future__ import annotations

import json
import logging
import math

import numpy as np
import pytest

import psm_model
from psm_model.description import saw_params
from psm_model.description.mounting import mounting_gravity
from psm_model.description.parameter_files import load_parameter_set
from psm_model.errors import ParameterSetError
from tests.helpers import assert_close
from tests.saw import reference
from tests.saw.support import PITCHES, arm_samples, closed_copy, saw_file

#: psm-model's arm limits: (lower, upper) of yaw, pitch, insertion.
LIMITS = {"si": ((-2.964, -1.265, 0.0), (2.964, 1.301, 0.29)),
          "classic": ((-1.588, -0.925025, 0.0), (1.588, 0.925025, 0.24))}


def _gravity(psm, q, pitch):
    psm.gravity = mounting_gravity(pitch)
    return psm.gravity_torque(q)[:, :3]


@pytest.mark.parametrize("arm, model, count", [("si", "full", 10_000), ("si", "simplified", 500),
                                                ("classic", "full", 500), ("classic", "simplified", 500)])
def test_gravity_is_the_controllers_when_the_axes_agree(arm, model, count, tmp_path):
    path = closed_copy(saw_file("PSM_Si_physical.json"), tmp_path)
    q = arm_samples(count, seed=7, lower=LIMITS[arm][0], upper=LIMITS[arm][1])
    gradient = reference.arm_gradient(reference.read_rows(path), q)
    psm = psm_model.load_model(model, params=path, arm=arm)
    for pitch in PITCHES:
        assert_close(_gravity(psm, q, pitch), gradient @ reference.base_acceleration(pitch), atol=1e-9,
                     what=f"{model} {arm} gravity at mounting pitch {pitch:.4f} rad")


def test_shipped_file_agrees_to_its_rounding(caplog):
    # PSM_Si_physical.json's three pitch angles sum to -3e-6 rad (its rounding), which tilts its
    # insertion axis off psm-model's (and the Si's DH table's): measured 1.9e-5 N m, logged.
    path = saw_file("PSM_Si_physical.json")
    q = arm_samples(2_000, seed=8)
    gradient = reference.arm_gradient(reference.read_rows(path), q)
    saw_params._reduced.cache_clear()  # reductions are remembered per process: log this one afresh
    with caplog.at_level(logging.WARNING):
        psm = psm_model.load_model("full", params=path, arm="si")
    for pitch in PITCHES:
        assert_close(_gravity(psm, q, pitch), gradient @ reference.base_acceleration(pitch), atol=1e-4,
                     what=f"gravity at mounting pitch {pitch:.4f} rad")
    assert any("reproduces the controller's gravity efforts to" in r.getMessage() for r in caplog.records)


def test_instrument_links_are_nominal():
    path = saw_file("PSM_Si_physical.json")
    parameter_set = load_parameter_set(path, arm="si")
    for link in ("roll_link", "wrist_pitch_link", "wrist_yaw_link", "jaw_link"):
        assert parameter_set.links[link].mass == pytest.approx(1e-3)
    # the insertion stage's mass is the file's row 7, less the four nominal instrument grams
    assert parameter_set.links["insertion_link"].mass == pytest.approx(0.637 - 4e-3, abs=1e-12)


def test_mass_on_insertion1_is_refused(tmp_path):
    rows = reference.read_rows(saw_file("PSM_Si_physical.json"))
    rows[5].update(mass=0.1, cx=0.0, cy=0.0, cz=0.0)
    path = tmp_path / "heavy.json"
    path.write_text(json.dumps({"DH": {"convention": "modified", "joints": rows}}))
    with pytest.raises(ParameterSetError, match=r"heavy\.json: row 6 'insertion1' carries 0\.1 kg"):
        load_parameter_set(path, arm="si")


def test_mounting_pitch_loader():
    q = arm_samples(20, seed=9, lower=LIMITS["classic"][0], upper=LIMITS["classic"][1])
    pitch = -math.pi / 4
    tilted = psm_model.load_model("full", mounting_pitch=pitch)
    explicit = psm_model.load_model("full", gravity=(0.0, -9.81 * math.sin(pitch), -9.81 * math.cos(pitch)))
    assert_close(tilted.gravity, explicit.gravity, atol=1e-15, what="gravity vector")
    assert_close(tilted.gravity_torque(q), explicit.gravity_torque(q), atol=1e-12, what="gravity torques")
    assert_close(mounting_gravity(0.0), np.array([0.0, 0.0, -9.81]), atol=0.0, what="p = 0")
