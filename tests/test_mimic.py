"""The mimic map, and Pinocchio 4.1's mimic-joint gaps (../shared/reference/pinocchio_mimic_notes.md).

Each gap has a test that fails if PsmModel's workaround is removed: it checks PsmModel against
the mimic-free reference AND checks that the raw Pinocchio call on the mimic model disagrees
with that reference (documenting why the workaround exists; should a future Pinocchio fix the
call, the second half fails and says so, and the workaround can go).
"""

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

from helpers import assert_close
from psm_model import DescriptionError, MimicMap, PsmModel, UnknownFrameError
from psm_model.description import rewrite_continuous_mimics
from psm_model.mimic import mimic_map
from reduced_reference import ReducedReference

MODELS = ["full", "simplified"]

#: The full model's parallelogram (docs/model.md): joint -> multiplier of pitch.
PARALLELOGRAM = {"pitch_bottom_bar": -1.0, "pitch_carrier": 1.0, "pitch_top_bar": -1.0, "pitch_front_bar": 1.0}


# --------------------------------------------------------------------------- the map G, b
@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("tool", ["400006", "420006"])
def test_mimic_map_equals_an_independent_parse_of_the_urdf(psm_loader, model, tool):
    psm = psm_loader(model, tool)
    ref = ReducedReference(psm.urdf_path, psm.joint_names)
    mm = psm.mimic_map
    assert mm.joint_names == psm.joint_names
    assert list(mm.full_joint_names) == ref.full_joint_names
    assert_close(mm.matrix, ref.G, atol=0, what=f"{model} G")
    assert_close(mm.offset, ref.b, atol=0, what=f"{model} b")


def test_full_model_mimics_are_the_parallelogram(full_psm):
    root = ET.parse(full_psm.urdf_path).getroot()
    found = {j.get("name"): (j.find("mimic").get("joint"), float(j.find("mimic").get("multiplier")), j.get("type"))
             for j in root.iter("joint") if j.find("mimic") is not None}
    assert found == {name: ("pitch", m, "revolute") for name, m in PARALLELOGRAM.items()}
    names = full_psm.mimic_map.full_joint_names
    G = full_psm.mimic_map.matrix
    for name, multiplier in PARALLELOGRAM.items():
        expected = np.zeros(7)
        expected[1] = multiplier
        assert_close(G[names.index(name)], expected, atol=0, what=f"row of {name}")


def test_simplified_map_is_the_identity(simplified_psm):
    assert_close(simplified_psm.mimic_map.matrix, np.eye(7), atol=0, what="G")
    assert_close(simplified_psm.mimic_map.offset, np.zeros(7), atol=0, what="b")


def test_mimic_map_methods_on_vectors_and_batches(full_psm, rng):
    mm = full_psm.mimic_map
    q = full_psm.random_configuration(rng, 6)
    tau_full = rng.normal(size=(6, mm.matrix.shape[0]))
    assert_close(mm.full_configuration(q), q @ mm.matrix.T + mm.offset, atol=1e-15, what="G q + b batch")
    assert_close(mm.full_configuration(q[0]), mm.matrix @ q[0] + mm.offset, atol=1e-15, what="G q + b")
    assert_close(mm.full_rate(q[1]), mm.matrix @ q[1], atol=1e-15, what="G v")
    assert_close(mm.reduce_effort(tau_full), tau_full @ mm.matrix, atol=1e-15, what="G^T tau batch")
    assert_close(mm.reduce_effort(tau_full[0]), mm.matrix.T @ tau_full[0], atol=1e-15, what="G^T tau")


def test_mimic_map_with_offsets_and_multipliers_from_any_urdf(tmp_path, rng):
    """A small chain with a scaled, offset mimic: G and b from Pinocchio equal the XML."""
    urdf = tmp_path / "chain.urdf"
    urdf.write_text("""<robot name="chain">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0.2 0 0"/>
    <axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    <mimic joint="j1" multiplier="-0.5" offset="0.25"/></joint>
</robot>""")
    psm = PsmModel.from_urdf(urdf)
    assert psm.joint_names == ("j1",)
    assert_close(psm.mimic_map.matrix, [[1.0], [-0.5]], atol=0, what="G")
    assert_close(psm.mimic_map.offset, [0.0, 0.25], atol=0, what="b")
    ref = ReducedReference(urdf, psm.joint_names)
    for _ in range(5):
        q, v, a = rng.uniform(-1, 1, size=(3, 1))
        assert_close(psm.rnea(q, v, a), ref.rnea(q, v, a), atol=1e-12, what="rnea with an offset mimic")


def test_mimic_map_refuses_mismatched_models(full_psm, simplified_psm):
    with pytest.raises(DescriptionError, match="missing from the mimic model"):
        mimic_map(simplified_psm.model, full_psm.full_model)
    assert isinstance(full_psm.mimic_map, MimicMap)


# --------------------------------------------------------------------------- gap 1: crba convention
def test_gap_crba_default_convention(full_psm, rng):
    """PsmModel.mass_matrix = G^T M_full G; the default-convention crba on the same mimic model
    is not (insertion and below sit under the parallelogram's mimic joints). Measured on pin
    4.1.0: the default crba is right on a fresh Data and wrong from the second call on."""
    ref = ReducedReference(full_psm.urdf_path, full_psm.joint_names)
    model, data = full_psm.model, full_psm.model.createData()
    worst = 0.0
    for q in full_psm.random_configuration(rng, 10):
        expected = ref.mass_matrix(q)
        assert_close(full_psm.mass_matrix(q), expected, atol=1e-10, what="PsmModel.mass_matrix")
        pin.crba(model, data, q)
        default = pin.crba(model, data, q)  # the second call, as in any loop
        default = np.triu(default) + np.triu(default, 1).T
        worst = max(worst, np.abs(default - expected).max())
    assert worst > 1e-3, f"default-convention crba now agrees (worst {worst:.2e}): the WORLD workaround may go"


def test_gap_crba_default_is_fine_without_mimic_joints(simplified_psm, rng):
    """The same default crba is right on the serial model: the gap needs a mimic joint."""
    model, data = simplified_psm.model, simplified_psm.model.createData()
    for q in simplified_psm.random_configuration(rng, 5):
        pin.crba(model, data, q)
        default = pin.crba(model, data, q)
        default = np.triu(default) + np.triu(default, 1).T
        assert_close(default, simplified_psm.mass_matrix(q), atol=1e-12, what="default crba, serial model")


# --------------------------------------------------------------------------- gap 2: Coriolis
def test_gap_coriolis_matrix(full_psm, rng):
    model, data = full_psm.model, full_psm.model.createData()
    worst = 0.0
    for q in full_psm.random_configuration(rng, 10):
        v = rng.normal(size=7)
        h, g = full_psm.nonlinear_effects(q, v), full_psm.gravity_torque(q)
        assert_close(full_psm.coriolis_matrix(q, v) @ v + g, h, atol=1e-10, what="PsmModel: C v + g = h")
        raw = pin.computeCoriolisMatrix(model, data, q, v)
        worst = max(worst, np.abs(raw @ v + g - h).max())
    assert worst > 1e-3, f"computeCoriolisMatrix on the mimic model now agrees (worst {worst:.2e})"


# --------------------------------------------------------------------------- gap 3: dJ/dt
@pytest.mark.parametrize("reference", ["LOCAL", "LOCAL_WORLD_ALIGNED"])
def test_gap_frame_jacobian_time_variation(full_psm, reference, rng):
    model, data = full_psm.model, full_psm.model.createData()
    fid = full_psm.frame_id("tool_tip_link")
    h = 1e-6
    worst = 0.0
    for q in full_psm.random_configuration(rng, 8):
        v = rng.normal(size=7)
        numeric = (full_psm.frame_jacobian(q + h * v, "tool_tip_link", reference)
                   - full_psm.frame_jacobian(q - h * v, "tool_tip_link", reference)) / (2 * h)
        assert_close(full_psm.frame_jacobian_time_variation(q, v, "tool_tip_link", reference), numeric,
                     atol=1e-8, what=f"PsmModel dJ/dt {reference}")
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.updateFramePlacements(model, data)
        raw = pin.getFrameJacobianTimeVariation(model, data, fid, getattr(pin.ReferenceFrame, reference))
        worst = max(worst, np.abs(raw - numeric).max())
    assert worst > 1e-3, f"getFrameJacobianTimeVariation {reference} now agrees (worst {worst:.2e})"


# --------------------------------------------------------------------------- gap 4: aba
def test_gap_aba_refuses_mimic_models_forward_dynamics_works(full_psm, rng):
    q = full_psm.random_configuration(rng)
    v, tau = rng.normal(size=7), rng.normal(size=7)
    with pytest.raises(RuntimeError, match="[Mm]imic"):
        pin.aba(full_psm.model, full_psm.model.createData(), q, v, tau)
    a = full_psm.forward_dynamics(q, v, tau)
    ref = ReducedReference(full_psm.urdf_path, full_psm.joint_names)
    assert_close(ref.rnea(q, v, a), tau, atol=1e-9, what="the reduced full tree's rnea at fd's answer")


def test_gap_kinetic_energy_refused_but_provided(full_psm, rng):
    q, v = full_psm.random_configuration(rng), rng.normal(size=7)
    with pytest.raises(RuntimeError, match="[Mm]imic"):
        pin.computeKineticEnergy(full_psm.model, full_psm.model.createData(), q, v)
    ref = ReducedReference(full_psm.urdf_path, full_psm.joint_names)
    assert_close(full_psm.kinetic_energy(q, v), ref.kinetic_energy(q, v), atol=1e-12, what="kinetic energy")


# --------------------------------------------------------------------------- gap 5: frame ids
def test_gap_missing_frame_name(full_psm):
    """getFrameId of a missing name returns nframes (an id that can crash if used); PsmModel
    checks the name first."""
    assert full_psm.model.getFrameId("no_such_link") == full_psm.model.nframes
    with pytest.raises(UnknownFrameError, match="no_such_link"):
        full_psm.forward_kinematics(np.zeros(7), "no_such_link")
    with pytest.raises(UnknownFrameError):
        full_psm.frame_jacobian(np.zeros(7), "no_such_link", "LOCAL")


# --------------------------------------------------------------------------- gap 6: continuous mimics
CONTINUOUS_MIMIC = """<robot name="c">
  <link name="base"/><link name="a"/><link name="b"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="continuous"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0"/>
    <axis xyz="0 0 1"/><mimic joint="j1" multiplier="-1"/></joint>
</robot>"""


def test_gap_continuous_mimic_refused_then_rewritten(tmp_path, rng, caplog):
    with pytest.raises(Exception, match="different sizes"):
        pin.buildModelFromXML(CONTINUOUS_MIMIC, mimic=True)
    with pytest.raises(DescriptionError, match="Pinocchio refused"):
        PsmModel(CONTINUOUS_MIMIC, source="inline")
    text, changed = rewrite_continuous_mimics(CONTINUOUS_MIMIC, "inline")
    assert changed == ["j2"]
    joint = [j for j in ET.fromstring(text).iter("joint") if j.get("name") == "j2"][0]
    assert joint.get("type") == "revolute" and joint.find("limit") is not None
    path = tmp_path / "c.urdf"
    path.write_text(CONTINUOUS_MIMIC)
    with caplog.at_level("INFO", logger="psm_model"):
        psm = PsmModel.from_urdf(path)
    assert "j2" in caplog.text and "revolute" in caplog.text
    assert psm.nq == 1
    for q in rng.uniform(-1, 1, size=(5, 1)):
        b = psm.forward_kinematics(q, "b")
        assert_close(b[:3, :3], np.eye(3), atol=1e-14, what="b's rotation: j1 and its -1 mimic cancel")
        assert_close(b[:3, 3], [0.1 * np.cos(q[0]), 0.1 * np.sin(q[0]), 0.0], atol=1e-14, what="b's origin")
