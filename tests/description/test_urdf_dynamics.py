"""URDF ``<dynamics damping friction>`` from a set's joint-side viscous and Coulomb terms.

Independent references: Pinocchio's URDF parser (``model.damping``, ``model.friction``), the
parameter set's ActuationModel, xacro run by hand on the shipped YAML file, and the render cache
(a set differing only in one friction coefficient must render anew).
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from psm_model import load_model, render_urdf
from psm_model.description import load_parameter_set
from psm_model.description.resources import MAIN_XACRO, urdf_directory

JOINTS = ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw")


def _joint_side(actuation, term):
    return np.array([actuation.coefficients.get(f"joint.{j}.{term}", 0.0) for j in JOINTS])


@pytest.mark.parametrize("variant", ["simplified", "full"])
def test_pinocchio_reads_the_joint_friction(variant):
    actuation = load_parameter_set("wpi2018").actuation
    psm = load_model(variant, params="wpi2018")
    columns = [psm.model.joints[psm.model.getJointId(j)].idx_v for j in JOINTS]
    assert np.array_equal(psm.model.damping[columns], _joint_side(actuation, "viscous"))
    assert np.array_equal(psm.model.friction[columns], _joint_side(actuation, "coulomb"))
    assert np.abs(psm.model.damping).max() > 0.1  # insertion's viscous friction, 0.376 N s/m
    # Pinocchio's dynamics do not use them: the rigid efforts are the set's as before
    reference = pin.buildModelFromXML(re.sub(r"\s*<dynamics[^>]*/>", "", render_urdf(variant, params="wpi2018")),
                                      mimic=True)
    q = np.array([0.2, -0.3, 0.1, 0.4, 0.2, -0.1, 0.3])
    v = np.array([0.5, -0.2, 0.05, 1.0, -0.5, 0.3, 0.2])
    data = reference.createData()
    np.testing.assert_allclose(psm.rnea(q, v, v), pin.rnea(reference, data, q, v, v), rtol=0, atol=1e-12)


def test_sets_without_actuation_have_no_dynamics_elements():
    for variant in ("full", "simplified"):
        text = render_urdf(variant, params="rbe501")
        assert "<dynamics" not in text
        model = load_model(variant, params="rbe501").model
        assert not np.any(model.damping) and not np.any(model.friction)


def test_xacro_reads_the_shipped_file_alike(tmp_path):
    # xacro run directly on urdf/params/wpi2018.yaml (not the renderer's copy) writes the same elements
    import xacro

    document = xacro.process_file(str(urdf_directory() / MAIN_XACRO),
                                  mappings={"model": "simplified", "params": str(urdf_directory() / "params" / "wpi2018.yaml")})
    by_hand = re.findall(r'<joint name="(\w+)"[^>]*>(?:(?!</joint>).)*?(<dynamics[^>]*/>)', document.toprettyxml(),
                         flags=re.S)
    rendered = re.findall(r'<joint name="(\w+)"[^>]*>(?:(?!</joint>).)*?(<dynamics[^>]*/>)',
                          render_urdf("simplified", params="wpi2018"), flags=re.S)
    assert [name for name, _ in rendered] == list(JOINTS)
    assert dict(by_hand) == dict(rendered)


def test_the_cache_key_follows_the_friction(tmp_path, monkeypatch):
    monkeypatch.setenv("PSM_MODEL_CACHE", str(tmp_path / "cache"))
    source = Path(urdf_directory() / "params" / "wpi2018.yaml").read_text()
    changed = tmp_path / "changed.yaml"
    target = "viscous: 0.3433738916"  # insertion's
    assert target in source
    changed.write_text(source.replace(target, "viscous: 0.5"))
    text = render_urdf("simplified", params=str(changed))
    assert 'damping="0.5"' in text
    assert 'damping="0.3433738916"' in render_urdf("simplified", params="wpi2018")
