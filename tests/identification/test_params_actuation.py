"""The optional actuation and identification sections of a parameter set (params.py)."""

from __future__ import annotations

import pytest
import yaml

from psm_model import load_model
from psm_model.description.parameter_files import load_parameter_set
from psm_model.errors import ParameterSetError


def _write(tmp_path, **sections):
    data = yaml.safe_load(load_parameter_set("rbe501").path.read_text())
    data.update(sections)
    path = tmp_path / "set.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


def test_sets_without_the_sections_have_no_actuation():
    parameter_set = load_parameter_set("rbe501")
    assert parameter_set.actuation is None and parameter_set.identified_for is None


def test_a_valid_section_loads_and_the_urdf_ignores_it(tmp_path):
    path = _write(tmp_path, actuation={"joints": {"yaw": {"coulomb": 0.1, "smoothing": 0.2}},
                                       "motors": {"jaw": {"offset": -0.01}}},
                  identification={"model": "simplified"})
    parameter_set = load_parameter_set(path)
    assert parameter_set.identified_for == "simplified"
    assert parameter_set.actuation.coefficients == {"joint.yaw.coulomb": 0.1, "motor.jaw.offset": -0.01}
    assert parameter_set.actuation.smoothing["yaw"] == 0.2
    assert load_model("full", params=path).nq == 7


@pytest.mark.parametrize("section, message", [
    ({"joints": {"yaw": {"coulomb": -0.1}}}, "actuation.joints.yaw.coulomb: must be non-negative"),
    ({"joints": {"yaw": {"spring": 0.1}}}, "actuation.joints.yaw.spring: unknown term"),
    ({"joints": {"elbow": {"coulomb": 0.1}}}, "actuation.joints: unknown name 'elbow'"),
    ({"motors": {"roll": {"coulomb": 0.1}}}, "actuation.motors: unknown name 'roll'"),
    ({"joints": {"yaw": {"viscous": "0.1"}}}, "actuation.joints.yaw.viscous: must be a finite number"),
    ({"tool": "999999"}, "actuation.tool"),
    ({"friction": {}}, "actuation: unknown key 'friction'"),
    ([1, 2], "actuation: expected a mapping"),
])
def test_bad_sections_name_the_file_and_the_field(tmp_path, section, message):
    path = _write(tmp_path, actuation=section)
    with pytest.raises(ParameterSetError) as info:
        load_parameter_set(path)
    assert str(path) in str(info.value) and message in str(info.value)


def test_a_bad_identified_variant_is_refused(tmp_path):
    path = _write(tmp_path, identification={"model": "serial"})
    with pytest.raises(ParameterSetError, match="identification.model must be 'full' or 'simplified'"):
        load_parameter_set(path)
