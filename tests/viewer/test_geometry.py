"""The arm's visual shapes and their poses, against yourdfpy's independent URDF parse and FK,
and against the geometry of the parallelogram and the remote centre of motion."""

from __future__ import annotations

import numpy as np
import pytest
import yourdfpy
from helpers import assert_close

from psm_model.viewer.geometry import CYLINDER_Y_TO_Z, ArmGeometry

VARIANTS = [("full", "400006"), ("simplified", "400006"), ("full", "420006")]


@pytest.fixture(scope="module")
def arms(psm_loader):
    return {key: ArmGeometry(psm_loader(*key)) for key in VARIANTS}


@pytest.fixture(scope="module")
def urdfs(psm_loader):
    return {key: yourdfpy.URDF.load(str(psm_loader(*key).urdf_path), build_scene_graph=True, load_meshes=True)
            for key in VARIANTS}


def _visuals(urdf):
    """(link, index, visual) for every visual, in URDF order per link."""
    for link in urdf.robot.links:
        for k, visual in enumerate(link.visuals):
            yield link.name, k, visual


@pytest.mark.parametrize("key", VARIANTS)
def test_shapes_are_the_urdf_visuals(arms, urdfs, key):
    arm, urdf = arms[key], urdfs[key]
    materials = {m.name: m.color.rgba for m in urdf.robot.materials}
    expected = {f"{link}_{k}": (link, visual) for link, k, visual in _visuals(urdf)}
    assert sorted(arm.names) == sorted(expected), "shape names differ from the URDF's visuals"
    for shape in arm.shapes:
        link, visual = expected[shape.name]
        assert shape.link == link
        geometry = visual.geometry
        if geometry.box is not None:
            assert shape.kind == "box"
            assert_close(shape.size, geometry.box.size, 1e-15, what=f"{shape.name} box size")
        elif geometry.cylinder is not None:
            assert shape.kind == "cylinder"
            assert_close(shape.size, [geometry.cylinder.radius, geometry.cylinder.length], 1e-15,
                         what=f"{shape.name} radius, length")
        else:
            assert shape.kind == "sphere"
            assert_close(shape.size, [geometry.sphere.radius], 1e-15, what=f"{shape.name} radius")
        # Pinocchio stores colours as float32
        assert_close(shape.rgba, materials[visual.material.name], 1e-7, what=f"{shape.name} rgba")
        channels = [(shape.colour >> shift) & 0xFF for shift in (16, 8, 0)]
        # float32 colours may round either way at a half step of 1/255
        assert_close(channels, 255 * np.asarray(materials[visual.material.name][:3]), 0.5 + 1e-4,
                     what=f"{shape.name} 0xRRGGBB channels")


@pytest.mark.parametrize("key", VARIANTS)
def test_placements_equal_yourdfpy_forward_kinematics(arms, urdfs, key, rng):
    arm, urdf = arms[key], urdfs[key]
    psm = arm.psm
    assert list(urdf.actuated_joint_names) == list(psm.joint_names)
    visuals = {f"{link}_{k}": (link, visual) for link, k, visual in _visuals(urdf)}
    q = psm.random_configuration(rng, size=6)
    poses = arm.placements(q)
    assert poses.shape == (6, len(arm.shapes), 4, 4)
    for qk, poses_k in zip(q, poses):
        urdf.update_cfg(qk)
        for shape, pose in zip(arm.shapes, poses_k):
            link, visual = visuals[shape.name]
            origin = visual.origin if visual.origin is not None else np.eye(4)
            expected = urdf.get_transform(link, urdf.base_link) @ origin
            assert_close(pose, expected, 1e-12, what=f"oMg of {shape.name} at q={qk.tolist()}")
    assert_close(arm.placements(q[2]), poses[2], 0.0, what="single q equals the batch row")


def _axis_ends(pose, length):
    """The two ends of a URDF cylinder (axis z) of this pose and length."""
    centre, axis = pose[:3, 3], pose[:3, 2]
    return centre - axis * length / 2, centre + axis * length / 2


def _angle(rotation_a, rotation_b):
    relative = rotation_a.T @ rotation_b
    return float(np.arccos(np.clip((np.trace(relative) - 1) / 2, -1, 1)))


def test_parallelogram_follows_pitch(arms, rng):
    """Back bar, front bar and carrier turn by the pitch change, the bottom and top bars keep
    their direction, and the bottom bar stays joined to the carrier."""
    arm = arms[("full", "400006")]
    index = {name: i for i, name in enumerate(arm.names)}
    for _ in range(5):
        q0 = arm.psm.random_configuration(rng)
        q1 = q0.copy()
        q1[1] = rng.uniform(arm.psm.lower_limits[1], arm.psm.upper_limits[1])
        turn = abs(q1[1] - q0[1])
        p0, p1 = arm.placements(q0), arm.placements(q1)
        yaw0, yaw1 = p0[index["yaw_link_0"]], p1[index["yaw_link_0"]]
        assert_close(yaw1, yaw0, 1e-15, what="the yaw link does not move with pitch")
        for bar, expected in [("back_bar_link_0", turn), ("front_bar_link_0", turn), ("carrier_link_0", turn),
                              ("bottom_bar_link_0", 0.0), ("top_bar_link_0", 0.0)]:
            got = _angle(p0[index[bar]][:3, :3], p1[index[bar]][:3, :3])
            assert_close(got, expected, 1e-7, what=f"rotation of {bar} for a pitch change of {turn}")
        for pose in (p0, p1):
            bottom = arm.shapes[index["bottom_bar_link_0"]]
            carrier = arm.shapes[index["carrier_link_0"]]
            bottom_end = _axis_ends(pose[index["bottom_bar_link_0"]], bottom.size[1])[1]
            carrier_start = _axis_ends(pose[index["carrier_link_0"]], carrier.size[1])[0]
            assert_close(bottom_end, carrier_start, 1e-12, what="bottom bar end = carrier pivot")


@pytest.mark.parametrize("key", VARIANTS)
def test_instrument_shaft_passes_through_the_rcm(arms, key, rng):
    """The remote centre of motion: the shaft's axis line passes through the rcm_link origin
    at every yaw, pitch and insertion."""
    arm = arms[key]
    shaft = arm.names.index("roll_link_0")
    for pose in arm.placements(arm.psm.random_configuration(rng, size=20))[:, shaft]:
        centre, axis = pose[:3, 3], pose[:3, 2]
        distance = np.linalg.norm(np.cross(axis, -centre))
        assert_close(distance, 0.0, 1e-12, what="distance of the shaft axis from the RCM")


def test_jaw_opens_with_the_jaw_joint(arms, rng):
    arm = arms[("full", "400006")]
    fixed, moving = arm.names.index("wrist_yaw_link_1"), arm.names.index("jaw_link_0")
    for jaw in rng.uniform(arm.psm.lower_limits[6], arm.psm.upper_limits[6], size=5):
        q = arm.psm.random_configuration(rng)
        q[6] = jaw
        poses = arm.placements(q)
        # both jaw halves are boxes along their frame's y axis, turning about the wrist-yaw z axis
        opening = np.arctan2(np.cross(poses[fixed][:3, 1], poses[moving][:3, 1]) @ poses[fixed][:3, 2],
                             poses[fixed][:3, 1] @ poses[moving][:3, 1])
        assert_close(opening, jaw, 1e-12, what="angle between the jaw halves")


def test_meshcat_cylinders_lie_along_the_urdf_axis(arms, rng):
    arm = arms[("full", "400006")]
    q = arm.psm.random_configuration(rng)
    urdf_poses, meshcat_poses = arm.placements(q), arm.meshcat_transforms(q)
    assert_close(CYLINDER_Y_TO_Z[:3, :3] @ [0, 1, 0], [0, 0, 1], 1e-15, what="y maps to z")
    for shape, urdf_pose, meshcat_pose in zip(arm.shapes, urdf_poses, meshcat_poses):
        if shape.kind == "cylinder":
            assert_close(meshcat_pose[:3, 1], urdf_pose[:3, 2], 1e-15, what=f"{shape.name} axis")
            assert_close(meshcat_pose[:3, 3], urdf_pose[:3, 3], 0.0, what=f"{shape.name} centre")
        else:
            assert_close(meshcat_pose, urdf_pose, 0.0, what=f"{shape.name} pose")


@pytest.mark.parametrize("key", VARIANTS)
def test_bounding_box_encloses_the_meshes(arms, urdfs, key, rng):
    """The box holds yourdfpy's triangulated scene and exceeds it by less than a radius."""
    arm, urdf = arms[key], urdfs[key]
    for q in arm.psm.random_configuration(rng, size=3):
        lower, upper = arm.bounding_box(q)
        urdf.update_cfg(q)
        mesh_lower, mesh_upper = urdf.scene.bounds
        assert np.all(lower <= mesh_lower + 1e-12) and np.all(upper >= mesh_upper - 1e-12), \
            f"box {lower}..{upper} does not hold the meshes {mesh_lower}..{mesh_upper}"
        assert_close(lower, mesh_lower, 0.036, what="lower corner")  # largest radius 0.035 m
        assert_close(upper, mesh_upper, 0.036, what="upper corner")
    batch = arm.psm.random_configuration(rng, size=4)
    lower, upper = arm.bounding_box(batch)
    singles = [arm.bounding_box(q) for q in batch]
    assert_close(lower, np.min([s[0] for s in singles], axis=0), 0.0, what="batch lower corner")
    assert_close(upper, np.max([s[1] for s in singles], axis=0), 0.0, what="batch upper corner")
