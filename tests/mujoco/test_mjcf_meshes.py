"""psm-mjcf --meshes: the dVRK meshes embedded inline in the MJCF.

The meshes are ../shared/reference/dvrk_model_meshes (beside the repository, never in it);
the tests that need them skip where they are absent, and fail instead under CI. The mesh
geoms are checked vertex by vertex against Pinocchio's placement of the same meshes (the
viewer's meshed model), and the dynamics against the primitive export.
"""

from __future__ import annotations

import logging
import os
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import REPO_ROOT, SHARED_REFERENCE
from helpers import assert_close
from scipy.spatial import cKDTree

from psm_model.cli.mjcf import main as psm_mjcf
from psm_model.description.meshes import JAW_HALVES, LFS_POINTER_HEADER, LINK_MESHES, MeshSource, all_meshes
from psm_model.errors import DescriptionError
from psm_model.mjcf import mjcf_text, urdf_to_mjcf

MESHES = SHARED_REFERENCE / "dvrk_model_meshes"
#: MuJoCo keeps mesh vertices as float32 and re-centres them: 1e-6 m is float32 at 1 m.
VERTEX_TOLERANCE = 1e-6
DYNAMICS_TOLERANCE = 1e-12


def _meshes_or_skip() -> Path:
    if (MESHES / "arms").is_dir():
        return MESHES
    message = f"dVRK meshes not available: {MESHES} (needs ../shared/reference beside the repo)"
    if os.environ.get("CI"):
        pytest.fail(f"{message}; CI is set, so this test must run")
    pytest.skip(message)


def _run(argv) -> int:
    try:
        return psm_mjcf(argv)
    except SystemExit as exit_info:
        return int(exit_info.code)


def _one_error_line(err: str) -> str:
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("psm-mjcf: error: "), err
    assert "Traceback" not in err
    return lines[0]


@pytest.fixture(scope="module")
def meshes():
    return _meshes_or_skip()


@pytest.fixture(scope="module")
def mesh_file(meshes, tmp_path_factory):
    """The MJCF written by ``psm-mjcf --meshes DIR -o FILE``."""
    out = tmp_path_factory.mktemp("mjcf") / "psm_meshes.xml"
    assert psm_mjcf(["--meshes", str(meshes), "--model", "full", "--params", "rbe501", "-o", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def mesh_arm(mesh_file, mujoco):
    from psm_model.backends.mujoco import MujocoModel

    return MujocoModel.from_xml(mesh_file)


def _geom_names(mujoco, model):
    return [mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) for g in range(model.ngeom)]


def _mesh_geoms(mujoco, model) -> dict[str, list[int]]:
    """URDF link name -> its mesh geoms (the jaw halves under their own link names)."""
    out: dict[str, list[int]] = {}
    for g, name in enumerate(_geom_names(mujoco, model)):
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH:
            out.setdefault(name.split("_visual_")[0], []).append(g)
    return out


def test_loads_from_another_folder_and_is_self_contained(mesh_file, mujoco, tmp_path, monkeypatch):
    text = mesh_file.read_text()
    assert " file=" not in text  # no mesh file referenced: the data is inline
    monkeypatch.chdir(tmp_path)
    model = mujoco.MjModel.from_xml_path(str(mesh_file))
    assert model.nq == 11 and model.nu == 7 and model.neq == 4  # the halves add no joint
    assert model.nmesh == len(re.findall(r"<mesh name=", text)) >= len(LINK_MESHES) + len(JAW_HALVES)


def test_every_link_with_a_mesh_has_mesh_geoms_that_collide_with_nothing(mesh_arm, mujoco):
    model = mesh_arm.mj_model
    by_link = _mesh_geoms(mujoco, model)
    assert set(by_link) == set(LINK_MESHES) | {h.link for h in JAW_HALVES}
    for link, geoms in by_link.items():
        for g in geoms:
            assert model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0, link
            assert model.geom_group[g] == 1
    # the meshes replace the primitives of those links (the jaw's with the halves)
    for g, name in enumerate(_geom_names(mujoco, model)):
        if name.split("_visual_")[0] in set(LINK_MESHES) | {"jaw_link"}:
            assert model.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH, name
    # the halves hang on the wrist-yaw body (visual only)
    wrist_yaw = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "wrist_yaw_link")
    assert all(model.geom_bodyid[g] == wrist_yaw for h in JAW_HALVES for g in by_link[h.link])
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, JAW_HALVES[0].link) == -1


def test_per_part_colours_are_the_files(mesh_arm, mujoco):
    model = mesh_arm.mj_model
    by_link = _mesh_geoms(mujoco, model)
    colours = {tuple(np.round(model.geom_rgba[g], 3)) for g in by_link["roll_link"]}
    assert len(colours) == len(by_link["roll_link"]) == 3  # the OBJ's three materials


@pytest.fixture(scope="module")
def pinocchio_meshes(meshes, full_psm):
    """The viewer's meshed model: Pinocchio places the same mesh files (with the halves)."""
    from psm_model.viewer import ArmGeometry
    from psm_model.viewer.models import with_dvrk_meshes

    return ArmGeometry(with_dvrk_meshes(full_psm, MeshSource(meshes)))


def _world_vertices_mujoco(mujoco, arm, q) -> dict[str, np.ndarray]:
    model = arm.mj_model
    data = mujoco.MjData(model)
    data.qpos[:] = arm.qpos(q)
    mujoco.mj_kinematics(model, data)
    out = {}
    for link, geoms in _mesh_geoms(mujoco, model).items():
        points = []
        for g in geoms:
            mesh = model.geom_dataid[g]
            start, count = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            local = model.mesh_vert[start:start + count].astype(float)
            points.append(local @ data.geom_xmat[g].reshape(3, 3).T + data.geom_xpos[g])
        out[link] = np.vstack(points)
    return out


def _world_vertices_pinocchio(geometry, q) -> dict[str, np.ndarray]:
    poses = geometry.placements(q)
    out: dict[str, list[np.ndarray]] = {}
    for shape, pose in zip(geometry.shapes, poses):
        if shape.part is not None:
            out.setdefault(shape.link, []).append(shape.part.vertices.astype(float) @ pose[:3, :3].T + pose[:3, 3])
    return {link: np.vstack(p) for link, p in out.items()}


def _set_distance(a: np.ndarray, b: np.ndarray) -> float:
    """The symmetric largest nearest-neighbour distance between two point sets [m]."""
    return max(cKDTree(b).query(a)[0].max(), cKDTree(a).query(b)[0].max())


def test_mesh_vertices_are_where_pinocchio_places_them(mesh_arm, pinocchio_meshes, mujoco, rng):
    halves = {h.link for h in JAW_HALVES}
    for _ in range(3):
        q = mesh_arm.random_configuration(rng)
        q[mesh_arm.joint_index("jaw")] = rng.uniform(0.3, 0.6)  # open [rad]
        closed = q.copy()
        closed[mesh_arm.joint_index("jaw")] = 0.0
        ours = _world_vertices_mujoco(mujoco, mesh_arm, q)
        theirs = _world_vertices_pinocchio(pinocchio_meshes, q)
        theirs_closed = _world_vertices_pinocchio(pinocchio_meshes, closed)
        assert set(ours) == set(theirs)
        for link in ours:
            # the halves do not open in MuJoCo: they sit where Pinocchio draws them at jaw = 0
            reference = theirs_closed[link] if link in halves else theirs[link]
            assert _set_distance(ours[link], reference) < VERTEX_TOLERANCE, link
        # and Pinocchio's do open
        assert _set_distance(ours[JAW_HALVES[0].link], theirs[JAW_HALVES[0].link]) > 1e-4


def test_dynamics_equal_the_primitive_export(mesh_arm, mujoco_models, rng):
    primitive = mujoco_models("full")
    q = primitive.random_configuration(rng, 20)
    v = rng.normal(size=q.shape)
    a = rng.normal(size=q.shape)
    assert_close(mesh_arm.rnea(q, v, a), primitive.rnea(q, v, a), atol=DYNAMICS_TOLERANCE)
    assert_close(mesh_arm.mass_matrix(q), primitive.mass_matrix(q), atol=DYNAMICS_TOLERANCE)
    assert_close(mesh_arm.forward_kinematics(q), primitive.forward_kinematics(q), atol=DYNAMICS_TOLERANCE)
    assert mesh_arm.mj_model.nbody == primitive.mj_model.nbody


def test_the_file_size_in_the_docs(mesh_file):
    text = (REPO_ROOT / "docs" / "mujoco.md").read_text()
    stated = re.search(r"psm-mjcf --meshes DIR -o psm\.xml` is (\d+\.\d) MB", text)
    assert stated, "docs/mujoco.md states the size of the mesh MJCF"
    assert abs(mesh_file.stat().st_size / 1e6 - float(stated.group(1))) <= 0.05


def test_prefix_and_simplified_model(meshes, mujoco):
    text = mjcf_text("simplified", prefix="PSM1_", meshes=MeshSource(meshes))
    model = mujoco.MjModel.from_xml_string(text)
    by_link = _mesh_geoms(mujoco, model)
    assert {"PSM1_roll_link", "PSM1_jaw_1_link", "PSM1_jaw_2_link"} <= set(by_link)
    assert model.nq == 7


def _partial_folder(meshes: Path, folder: Path) -> Path:
    """A meshes folder of symbolic links (nothing copied): the base a Git LFS pointer, the
    second jaw half missing."""
    for mesh in all_meshes():
        (folder / mesh).parent.mkdir(parents=True, exist_ok=True)
        if mesh == LINK_MESHES["base_link"].mesh:
            (folder / mesh).write_bytes(LFS_POINTER_HEADER + b"v1\noid sha256:0123\nsize 1\n")
        elif mesh != JAW_HALVES[1].visual.mesh:
            os.symlink(meshes / mesh, folder / mesh)
    return folder


def test_missing_meshes_keep_primitives_with_one_warning(meshes, mujoco, tmp_path, caplog):
    folder = _partial_folder(meshes, tmp_path / "meshes")
    out = tmp_path / "psm.xml"
    with caplog.at_level(logging.WARNING):
        assert psm_mjcf(["--meshes", str(folder), "-o", str(out)]) == 0
    warnings = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(warnings) == 1 and "PSM_base.dae (a Git LFS pointer)" in warnings[0], warnings
    assert "tip_006_2.obj (missing)" in warnings[0] and "\n" not in warnings[0]
    model = mujoco.MjModel.from_xml_path(str(out))
    by_link = _mesh_geoms(mujoco, model)
    assert "base_link" not in by_link and "jaw_1_link" not in by_link  # halves come in pairs
    names = _geom_names(mujoco, model)
    assert any(n.startswith("base_link_visual_") for n in names)  # its primitives
    assert any(n.startswith("jaw_link_visual_") for n in names)


@pytest.mark.parametrize("value, fragment", [
    ("package", "--meshes package: package:// URIs mean nothing to MuJoCo"),
    ("NOWHERE", "is not a folder"),
    ("EMPTY", "holds neither arms/ nor instruments/"),
])
def test_bad_mesh_folders_are_one_line_exit_2_nothing_written(value, fragment, tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    value = value.replace("NOWHERE", str(tmp_path / "nowhere")).replace("EMPTY", str(tmp_path / "empty"))
    out = tmp_path / "psm.xml"
    assert _run(["--meshes", value, "-o", str(out)]) == 2
    captured = capsys.readouterr()
    assert fragment in _one_error_line(captured.err)
    assert captured.out == "" and not out.exists()


def test_bare_meshes_without_a_folder_anywhere(tmp_path, capsys, monkeypatch):
    for variable in ("DVRK_MODEL_MESHES", "ROS_PACKAGE_PATH", "AMENT_PREFIX_PATH"):
        monkeypatch.delenv(variable, raising=False)
    out = tmp_path / "psm.xml"
    assert _run(["--meshes", "-o", str(out)]) == 2
    assert "no dVRK meshes found" in _one_error_line(capsys.readouterr().err)
    assert not out.exists()


def test_an_unreadable_mesh_is_one_line_and_nothing_written(meshes, tmp_path, capsys):
    folder = tmp_path / "meshes"
    for mesh in all_meshes():
        (folder / mesh).parent.mkdir(parents=True, exist_ok=True)
        if mesh == LINK_MESHES["yaw_link"].mesh:
            (folder / mesh).write_text("<COLLADA>not a mesh")
        else:
            os.symlink(meshes / mesh, folder / mesh)
    out = tmp_path / "psm.xml"
    assert _run(["--meshes", str(folder), "-o", str(out)]) == 2
    assert "PSM_yaw.dae: cannot read the mesh" in _one_error_line(capsys.readouterr().err)
    assert not out.exists()


def test_the_library_refuses_package_uris_and_heavy_visual_only_links(full_psm):
    from psm_model.errors import InvalidValueError

    with pytest.raises(InvalidValueError, match="package:// mesh URIs are meaningless"):
        mjcf_text(meshes=MeshSource(None, package_uris=True))
    with pytest.raises(DescriptionError, match="visual-only link 'jaw_link' has a mass"):
        urdf_to_mjcf(full_psm.urdf_text, visual_only_links=["jaw_link"])
    with pytest.raises(DescriptionError, match="visual-only link 'wrist_yaw_link' has child links"):
        urdf_to_mjcf(full_psm.urdf_text, visual_only_links=["wrist_yaw_link"])
