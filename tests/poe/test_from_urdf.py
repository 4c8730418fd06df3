"""Building the tree from a yourdfpy parse: structure, mimic coupling, fixed joints, errors.

The tree and the coupling are compared with what Pinocchio builds from the same file (its
own URDF parser); malformed files must give one DescriptionError naming the file.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers import assert_close
from poe.support import assert_scaled, poe_psm
from psm_model import DescriptionError, PsmModel
from psm_model.constants import PSM_JOINTS
from psm_model.backends.poe import PoeModel
from psm_model.backends.poe.from_urdf import build_tree, load_urdf



@pytest.mark.parametrize("model", ["full", "simplified"])
def test_psm_coupling_and_limits_equal_pinocchio(model, psm_loader):
    poe = poe_psm(model, "400006")
    reference = psm_loader(model, "400006")
    assert poe.joint_names == PSM_JOINTS == reference.joint_names
    ours, theirs = poe.mimic_map, reference.mimic_map
    assert set(ours.full_joint_names) == set(theirs.full_joint_names)
    order = [theirs.full_joint_names.index(name) for name in ours.full_joint_names]
    assert_close(ours.matrix, theirs.matrix[order], what="G")
    assert_close(ours.offset, theirs.offset[order], what="b")
    assert_close(poe.lower_limits, reference.lower_limits, what="lower limits")
    assert_close(poe.upper_limits, reference.upper_limits, what="upper limits")
    assert poe.total_mass() == pytest.approx(reference.total_mass(), rel=1e-14)


def test_full_psm_tree_structure():
    tree = poe_psm("full", "400006").tree
    parent = {name: (tree.names[p] if p >= 0 else None) for name, p in zip(tree.names, tree.parents)}
    assert parent["yaw_link"] is None
    assert parent["back_bar_link"] == parent["front_bar_link"] == "yaw_link"
    assert parent["bottom_bar_link"] == parent["top_bar_link"] == "back_bar_link"
    assert parent["carrier_link"] == "bottom_bar_link"
    assert parent["insertion_link"] == "carrier_link"
    assert parent["jaw_link"] == "wrist_yaw_link"
    assert tree.size == 12 - 1  # 11 movable joints: 7 actuated, 4 mimic
    kinds = dict(zip(tree.joint_names, poe_psm("full", "400006").urdf_tree.joint_types))
    assert kinds["insertion"] == "prismatic" and kinds["pitch_carrier"] == "revolute"


def test_fixed_joints_attach_links_to_their_bodies():
    urdf_tree = poe_psm("full", "400006").urdf_tree
    body, tip_in_body = urdf_tree.attachments["tool_tip_link"]
    assert urdf_tree.tree.names[body] == "wrist_yaw_link"
    assert_close(tip_in_body[:3, 3], [0.0, 0.0102, 0.0], atol=1e-15, what="tip offset on the wrist-yaw body")
    assert urdf_tree.attachments["base_link"][0] == -1
    assert urdf_tree.root_link == "rcm_link"


def test_official_dvrk_urdf_with_continuous_mimics_matches_pinocchio(official_urdf, rng):
    poe = PoeModel.from_urdf(official_urdf, prefix="PSM1_")
    reference = PsmModel.from_urdf(official_urdf, prefix="PSM1_")
    assert poe.joint_names == reference.joint_names
    assert set(poe.link_names) == set(reference.link_names)
    q = reference.random_configuration(rng, 3)
    for k in range(len(q)):
        for link, pose in reference.link_poses(q[k]).items():
            assert_scaled(poe.forward_kinematics(q[k], link), pose, what=f"official {link}")
        assert_scaled(poe.frame_jacobian(q[k], "PSM1_tool_tip_link", "WORLD"),
                      reference.frame_jacobian(q[k], "PSM1_tool_tip_link", "WORLD"), what="official tip Jacobian")


# ---------------------------------------------------------------------------- small URDFs
def _write(tmp_path, body: str, name: str = "robot.urdf"):
    path = tmp_path / name
    path.write_text(f'<?xml version="1.0"?>\n<robot name="r">\n{body}\n</robot>\n')
    return path


def _link(name, mass=None, xyz="0 0 0", rpy="0 0 0"):
    if mass is None:
        return f'<link name="{name}"/>'
    return (f'<link name="{name}"><inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>'
            f'<inertia ixx="0.3" iyy="0.2" izz="0.1" ixy="0.01" ixz="0.02" iyz="0.03"/></inertial></link>')


def _joint(name, kind, parent, child, xyz="0 0 0", rpy="0 0 0", axis="0 0 1", extra=""):
    limit = '<limit lower="-1" upper="1" effort="1" velocity="1"/>' if kind in ("revolute", "prismatic") else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/>{limit}{extra}</joint>')


def test_fixed_links_merge_their_inertia_into_the_parent_body(tmp_path, rng):
    """A mass on a fixed child link moves with its body: compare with Pinocchio, which merges too."""
    import pinocchio as pin

    body = "\n".join([
        _link("base"), _link("a", 1.0, "0.1 0 0"), _link("b", 2.0, "0 0.2 0.1", "0.3 0.2 0.1"), _link("c", 0.5, "0 0 0.3"),
        _joint("j1", "revolute", "base", "a", "0 0 0.1", "0.1 0 0", "0 1 0"),
        _joint("weld", "fixed", "a", "b", "0.3 0 0", "0 0.5 0"),
        _joint("j2", "prismatic", "b", "c", "0 0.1 0", "0 0 0.4", "1 0 0"),
    ])
    path = _write(tmp_path, body)
    poe = PoeModel.from_urdf(path)
    assert poe.tree.names == ("a", "c")
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    q = poe.random_configuration(rng, 4)
    v = rng.normal(size=q.shape)
    a = rng.normal(size=q.shape)
    tau = poe.rnea(q, v, a)
    for k in range(len(q)):
        assert_scaled(tau[k], pin.rnea(model, data, q[k], v[k], a[k]), what="rnea with a welded link")
        pin.framesForwardKinematics(model, data, q[k])
        assert_scaled(poe.forward_kinematics(q[k], "b"), data.oMf[model.getFrameId("b")].homogeneous, what="b pose")


def test_mimic_chains_and_offsets_compose(tmp_path):
    body = "\n".join([
        _link("base"), _link("a", 1.0), _link("b", 1.0), _link("c", 1.0),
        _joint("j1", "revolute", "base", "a"),
        _joint("j2", "revolute", "a", "b", extra='<mimic joint="j1" multiplier="2" offset="0.5"/>'),
        _joint("j3", "continuous", "b", "c", extra='<mimic joint="j2" multiplier="-3" offset="0.25"/>'),
    ])
    poe = PoeModel.from_urdf(_write(tmp_path, body))
    assert poe.joint_names == ("j1",)
    assert_close(poe.full_configuration(np.array([0.1])), [0.1, 0.7, -3 * 0.7 + 0.25], atol=1e-15, what="q_full")
    assert_close(poe.mimic_map.matrix, [[1.0], [2.0], [-6.0]], what="G")


def test_continuous_joints_get_limits_of_plus_minus_pi(tmp_path):
    body = "\n".join([_link("base"), _link("a", 1.0), _joint("spin", "continuous", "base", "a")])
    poe = PoeModel.from_urdf(_write(tmp_path, body))
    assert_close(poe.lower_limits, [-np.pi], what="lower")
    assert_close(poe.upper_limits, [np.pi], what="upper")


@pytest.mark.parametrize("body,message", [
    ("<link name='a'/><link name='b'/>", "one root link"),
    (_link("base") + _link("a") + _joint("float", "floating", "base", "a"), "type 'floating'"),
    (_link("base") + _link("a") + _joint("fix", "fixed", "base", "a"), "no movable joint"),
    (_link("base") + _link("a") + _link("b")
     + _joint("j1", "revolute", "base", "a", extra='<mimic joint="j2"/>')
     + _joint("j2", "revolute", "a", "b", extra='<mimic joint="j1"/>'), "mimic"),
    (_link("base") + _link("a") + _link("b") + _joint("j1", "revolute", "base", "a")
     + _joint("j2", "revolute", "a", "b", extra='<mimic joint="nothing"/>'), "'nothing'"),
])
def test_unsupported_trees_are_refused_with_the_file_named(tmp_path, body, message):
    path = _write(tmp_path, body)
    with pytest.raises(DescriptionError) as error:
        PoeModel.from_urdf(path)
    assert str(path) in str(error.value) and message in str(error.value)
    assert "\n" not in str(error.value)


def test_missing_and_malformed_files_are_refused(tmp_path):
    with pytest.raises(DescriptionError, match="no such URDF file"):
        load_urdf(tmp_path / "absent.urdf")
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='r'><link name='a'></robot>")
    with pytest.raises(DescriptionError) as error:
        PoeModel.from_urdf(bad)
    assert str(bad) in str(error.value)


def test_build_tree_accepts_a_parsed_urdf(psm_loader):
    path = psm_loader("simplified", "400006").urdf_path
    built = build_tree(load_urdf(path), source=str(path))
    assert built.tree.names == poe_psm("simplified", "400006").tree.names
