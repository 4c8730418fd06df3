"""psm-view with the dVRK's own meshes: files read and scaled right (against Pinocchio's own
mesh loader, assimp through coal, and pycollada), decimation of heavy files, poses against
yourdfpy's FK, the exported page, and the official dVRK URDF replaying a joints CSV.

The meshes are ../shared/reference/dvrk_model_meshes (beside the repository, never in it); the
tests that need them skip where they are absent.
"""

from __future__ import annotations

import re
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest
import trimesh
import yourdfpy
from helpers import assert_close

from psm_model.cli.view import main as psm_view
from psm_model.description.meshes import JAW_HALVES, LINK_MESHES, MeshSource
from psm_model.io import read_joint_trajectory
from psm_model.backends.pinocchio import PsmModel
from psm_model.viewer import ArmGeometry, prepare_replay, write_replay_html
from psm_model.description.mesh_files import MAX_FACES, cluster_vertices, load_mesh_file
from psm_model.viewer.models import csv_columns, load_other_urdf, with_dvrk_meshes
from psm_model.viewer.scene import ARM_PATH

from .support import (
    decode_html_commands,
    shared_meshes_or_skip,
    sinusoidal_joints,
    write_joints,
)

FRAME_TOLERANCE = 2e-5      # dvrk_model writes pi/2 as 1.5708
CARRIER_TOLERANCE = 1.3e-3  # the carrier pivots differ (see tests/description/test_meshes.py)


@pytest.fixture(scope="module")
def meshes():
    return shared_meshes_or_skip()


@pytest.fixture(scope="module")
def meshed_psm(full_psm, meshes):
    return with_dvrk_meshes(full_psm, MeshSource(meshes))


@pytest.fixture(scope="module")
def arm(meshed_psm):
    return ArmGeometry(meshed_psm)


def _visual_origins(urdf):
    return {link.name: (v.origin if v.origin is not None else np.eye(4)) for link in urdf.robot.links
            for v in link.visuals if v.geometry.mesh is not None}


def test_mesh_files_are_read_and_scaled_as_pinocchio_reads_them(arm, meshed_psm):
    """trimesh (here) and assimp (Pinocchio's loader, through coal) read each file to the same
    bounding box in metres, with the URDF's scale (0.1 for the decimetre OBJ files)."""
    geometry = pin.buildGeomFromUrdfString(meshed_psm.model, meshed_psm.urdf_text, pin.GeometryType.VISUAL)
    by_file = {}
    for shape in arm.shapes:
        if shape.kind == "mesh":
            by_file.setdefault(shape.mesh_file, []).append(shape.part.vertices)
    assert len(by_file) == len(LINK_MESHES) + len(JAW_HALVES)
    compared = 0
    for obj in geometry.geometryObjects:
        if obj.meshPath not in by_file:
            continue
        reference = np.asarray(obj.geometry.vertices())  # scaled by Pinocchio
        ours = np.vstack(by_file[obj.meshPath])
        assert_close(ours.min(axis=0), reference.min(axis=0), 1e-6, what=f"{obj.meshPath} lower corner")
        assert_close(ours.max(axis=0), reference.max(axis=0), 1e-6, what=f"{obj.meshPath} upper corner")
        assert len(by_file[obj.meshPath]) >= 1
        compared += 1
    assert compared == len(by_file)


def test_colours_are_the_files_materials(meshes):
    """COLLADA colours against pycollada's reading of the effects; OBJ against the .mtl Kd line."""
    import collada

    for name in ("PSM_pitch_2.dae", "PSM_pitch_4.dae", "PSM_base.dae"):
        path = meshes / "arms" / "Classic" / "PSM" / name
        diffuse = {tuple(np.round(e.diffuse[:3], 6)) for e in collada.Collada(str(path)).effects
                   if isinstance(e.diffuse, tuple)}
        shown = {tuple(np.round(p.rgba[:3], 6)) for p in load_mesh_file(path).parts}
        assert shown <= diffuse, (name, shown, diffuse)
    mtl = (meshes / "instruments/wrist_yaw/0091/wrist_yaw_0091.mtl").read_text()
    kd = [float(v) for v in re.search(r"^\s*Kd\s+(\S+)\s+(\S+)\s+(\S+)", mtl, flags=re.MULTILINE).groups()]
    (part,) = load_mesh_file(meshes / "instruments/wrist_yaw/0091/wrist_yaw_0091.obj").parts
    assert_close(part.rgba[:3], kd, 1 / 255 + 1e-9, what="wrist_yaw colour")


def test_no_dvrk_file_is_decimated_and_the_counts(arm):
    files = {s.mesh_file for s in arm.shapes if s.kind == "mesh"}
    loaded = [load_mesh_file(f, scale) for f, scale in {(s.mesh_file, s.size) for s in arm.shapes
                                                       if s.kind == "mesh"}]
    assert len(loaded) == len(files)
    assert not any(m.decimated for m in loaded)
    # every triangle of the files is shown (vertices are merged, then split at sharp edges)
    assert sum(m.face_count for m in loaded) == sum(m.file_faces for m in loaded)
    assert max(m.file_faces for m in loaded) < MAX_FACES


def test_a_heavy_file_is_decimated_and_stays_close(tmp_path):
    sphere = trimesh.creation.icosphere(subdivisions=7, radius=0.05)  # 327,680 triangles
    path = tmp_path / "sphere.stl"
    sphere.export(path)
    mesh = load_mesh_file(path, max_faces=20_000)
    assert mesh.decimated and mesh.file_faces == len(sphere.faces)
    assert 1_000 < mesh.face_count <= 20_000
    (part,) = mesh.parts
    radius = np.linalg.norm(part.vertices, axis=1)
    assert np.abs(radius - 0.05).max() < 0.05 * 0.05, "decimated vertices left the surface"
    # the decimated surface still covers the sphere: its area is within 2 %
    area = trimesh.Trimesh(part.vertices, part.faces, process=False).area
    assert abs(area / sphere.area - 1) < 0.02
    # clustering a grid finer than the vertex spacing keeps every triangle
    vertices, faces = cluster_vertices(np.asarray(sphere.vertices), np.asarray(sphere.faces), 1e-6)
    assert len(faces) == len(sphere.faces) and len(vertices) == len(sphere.vertices)


def test_mesh_poses_are_yourdfpys(arm, meshed_psm, rng, tmp_path):
    path = tmp_path / "meshed.urdf"
    path.write_text(meshed_psm.urdf_text)
    urdf = yourdfpy.URDF.load(str(path), load_meshes=False)
    origins = _visual_origins(urdf)
    mesh_shapes = [k for k, s in enumerate(arm.shapes) if s.kind == "mesh"]
    assert {arm.shapes[k].link for k in mesh_shapes} == set(origins)
    for _ in range(6):
        q = meshed_psm.random_configuration(rng)
        poses = arm.meshcat_transforms(q)
        urdf.update_cfg(q)
        for k in mesh_shapes:
            link = arm.shapes[k].link
            expected = urdf.get_transform(link, "rcm_link") @ origins[link]
            assert_close(poses[k], expected, 1e-12, what=f"{arm.shapes[k].name}")


def test_the_camera_frames_the_mesh_arm(arm):
    """The bounding box holds every vertex of every mesh (at two configurations)."""
    for q in (np.zeros(7), np.array([0.5, -0.6, 0.2, 1.0, 0.5, -0.5, 0.8])):
        lower, upper = arm.bounding_box(q)
        poses = arm.placements(q)
        for shape, pose in zip(arm.shapes, poses):
            if shape.kind != "mesh":
                continue
            world = shape.part.vertices.astype(float) @ pose[:3, :3].T + pose[:3, 3]
            assert (world.min(axis=0) >= lower - 1e-6).all() and (world.max(axis=0) <= upper + 1e-6).all()


@pytest.fixture(scope="module")
def exported(meshes, tmp_path_factory):
    folder = tmp_path_factory.mktemp("mesh-export")
    t, q = sinusoidal_joints(duration=2.0, rate=30.0)
    joints = write_joints(folder / "joints.csv", t, q)
    page = folder / "arm.html"
    assert psm_view([str(joints), "--meshes", str(meshes), "--html", str(page)]) == 0
    official = folder / "official.html"
    from conftest import OFFICIAL_URDF

    if OFFICIAL_URDF.is_file():
        assert psm_view([str(joints), "--urdf", str(OFFICIAL_URDF), "--meshes", str(meshes),
                         "--html", str(official)]) == 0
    return {"folder": folder, "joints": joints, "page": page, "official": official,
            "trajectory": read_joint_trajectory(joints)}


def test_exported_page_holds_the_meshes(exported, arm):
    text = exported["page"].read_text()
    size = len(text.encode())
    assert size < 6e6, f"the page is {size / 1e6:.1f} MB"
    assert not re.search(r"<(script|img|link|iframe)[^>]*\b(src|href)\s*=", text, flags=re.IGNORECASE)
    assert set(re.findall(r"https?://[^\s\"'<>)\\]+", text)) <= {"http://www.w3.org/1999/xhtml"}
    commands = decode_html_commands(text)
    objects = {c["path"]: c["object"] for c in commands if c["type"] == "set_object"}
    for shape in arm.shapes:
        if shape.kind != "mesh":
            continue
        geometry = objects[f"{ARM_PATH}/{shape.name}"]["geometries"][0]
        assert geometry["type"] == "BufferGeometry"
        position = np.frombuffer(geometry["data"]["attributes"]["position"]["array"].data, dtype=np.float32)
        index = np.frombuffer(geometry["data"]["index"]["array"].data, dtype=np.uint32)
        assert_close(position.reshape(-1, 3), shape.part.vertices, 0.0, what=f"{shape.name} vertices")
        assert np.array_equal(index.reshape(-1, 3), shape.part.faces)


def _initial_poses(page):
    commands = decode_html_commands(page.read_text())
    return {c["path"][len(ARM_PATH) + 1:]: np.array(c["matrix"]).reshape(4, 4).T for c in commands
            if c["type"] == "set_transform" and c["path"].startswith(ARM_PATH + "/")}


def test_the_official_urdf_replays_the_csv(exported, official_urdf, meshes):
    """psm-view --urdf: the official model's meshes at the CSV's first sample sit where
    yourdfpy's FK of the official URDF puts them, and within the frame tolerances of where
    psm-model's meshed URDF puts the same meshes."""
    q0 = exported["trajectory"].q[0]
    official = yourdfpy.URDF.load(str(official_urdf), load_meshes=False)
    official.update_cfg(dict(zip(official.actuated_joint_names, q0)))  # names equal psm-model's
    poses = _initial_poses(exported["official"])
    origins = _visual_origins(official)
    ours = _initial_poses(exported["page"])
    checked = 0
    for link, origin in origins.items():
        name = f"{link}_0"
        names = [n for n in poses if n == name or n.startswith(name + "_part")]
        assert names, f"no shape for {link}'s mesh"
        expected = official.get_transform(link, "world") @ origin
        for n in names:
            assert_close(poses[n], expected, 1e-6, what=f"official {n}")  # float32 in meshcat
        short = link[len("PSM1_"):]
        mine = next(k for k, v in LINK_MESHES.items() if v.dvrk_link == short) if short not in \
            {h.link for h in JAW_HALVES} else short
        tolerance = CARRIER_TOLERANCE if mine == "carrier_link" else FRAME_TOLERANCE
        for n in names:
            assert_close(ours[n.replace(link, mine, 1)], poses[n], tolerance, what=f"{mine} vs official {link}")
        checked += 1
    assert checked == len(LINK_MESHES) + len(JAW_HALVES)


def test_joint_names_of_older_dvrk_urdfs_are_matched(official_urdf, meshes, tmp_path):
    text = official_urdf.read_text()
    for name in ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw"):
        text = re.sub(rf'(joint="|joint name="){name}"', rf'\1PSM1_outer_{name}"', text)
    text = text.replace('joint name="jaw"', 'joint name="PSM1_jaw"').replace('joint="jaw"', 'joint="PSM1_jaw"')
    path = tmp_path / "old.urdf"
    path.write_text(text)
    psm = load_other_urdf(path, MeshSource(meshes))
    assert psm.prefix == "PSM1_" and psm.joint_names[0] == "PSM1_outer_yaw"
    assert list(csv_columns(psm)) == list(range(7))
    # a joint psm-model does not know
    path.write_text(text.replace("PSM1_outer_roll", "PSM1_spin"))
    from psm_model.errors import DescriptionError

    with pytest.raises(DescriptionError, match="joint 'PSM1_spin' matches none"):
        csv_columns(load_other_urdf(path, MeshSource(meshes)))


@pytest.mark.parametrize("arguments, message", [
    (["--meshes", "NOWHERE"], "is not a folder"),
    (["--meshes", "package"], "no dvrk_model package"),
    (["--urdf", "NOWHERE.urdf"], "nowhere.urdf: cannot read"),
    (["--urdf", "OFFICIAL"], "names its meshes package://dvrk_model/meshes/...: give dvrk_model's meshes folder"),
])
def test_bad_mesh_options(arguments, message, tmp_path, monkeypatch):
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    monkeypatch.delenv("AMENT_PREFIX_PATH", raising=False)
    monkeypatch.delenv("DVRK_MODEL_MESHES", raising=False)
    from conftest import OFFICIAL_URDF

    if "OFFICIAL" in arguments and not OFFICIAL_URDF.is_file():
        pytest.skip(f"reference URDF not available: {OFFICIAL_URDF}")
    t, q = sinusoidal_joints(duration=1.0, rate=10.0)
    joints = write_joints(tmp_path / "j.csv", t, q)
    arguments = [a.replace("NOWHERE", str(tmp_path / "nowhere")).replace("OFFICIAL", str(OFFICIAL_URDF))
                 for a in arguments]
    page = tmp_path / "out.html"
    result = subprocess.run([sys.executable, "-m", "psm_model.cli.view", str(joints), *arguments, "--html", str(page)],
                            capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 2, result.stderr
    assert message in result.stderr and result.stderr.strip().count("\n") == 0 and "Traceback" not in result.stderr
    assert not page.exists()


def test_missing_meshes_keep_primitives_in_the_view(full_psm, meshes, tmp_path):
    import os

    folder = tmp_path / "meshes"
    for visual in LINK_MESHES.values():
        if visual.dvrk_link != "yaw_link":
            (folder / visual.mesh).parent.mkdir(parents=True, exist_ok=True)
            os.symlink(meshes / visual.mesh, folder / visual.mesh)
    arm = ArmGeometry(with_dvrk_meshes(full_psm, MeshSource(folder)))
    kinds = {}
    for shape in arm.shapes:
        kinds.setdefault(shape.link, set()).add(shape.kind)
    assert kinds["yaw_link"] == {"cylinder"} and kinds["base_link"] == {"mesh"}
    assert "jaw_1_link" not in kinds and kinds["jaw_link"] == {"box"}  # no tip meshes: one jaw body
    t, q = sinusoidal_joints(duration=1.0, rate=10.0)
    replay = prepare_replay(arm, read_joint_trajectory(write_joints(tmp_path / "j.csv", t, q)))
    assert write_replay_html(tmp_path / "a.html", replay).is_file()


def test_dynamics_of_the_viewed_model_are_psm_models(meshed_psm, full_psm, rng):
    assert isinstance(meshed_psm, PsmModel) and meshed_psm.nq == full_psm.nq
    q = full_psm.random_configuration(rng)
    assert_close(meshed_psm.gravity_torque(q), full_psm.gravity_torque(q), 1e-12, what="gravity torque")
    assert_close(meshed_psm.forward_kinematics(q), full_psm.forward_kinematics(q), 1e-15, what="tip")


def test_an_unreadable_mesh_is_one_line(tmp_path, capsys):
    from psm_model.description.meshes import all_meshes

    folder = tmp_path / "meshes"
    for mesh in all_meshes():
        (folder / mesh).parent.mkdir(parents=True, exist_ok=True)
        (folder / mesh).write_text("not a mesh\n")
    t, q = sinusoidal_joints(duration=1.0, rate=10.0)
    joints = write_joints(tmp_path / "j.csv", t, q)
    page = tmp_path / "out.html"
    assert psm_view([str(joints), "--meshes", str(folder), "--html", str(page)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "cannot load the visuals" in err[0] and "PSM_base.dae" in err[0], err
    assert not page.exists()
