"""The dVRK's own meshes on psm-model's URDF (psm_model.description.meshes).

References: the official dVRK PSM1 URDF and its meshes (../shared/reference, beside the
repository; tests that need them skip where they are absent), parsed and moved by yourdfpy,
independently of Pinocchio and of the code under test. dvrk_model writes pi/2 as 1.5708 in
some origins, so its frames agree with psm-model's to about 1e-5 (tolerance 2e-5); the carrier
mesh differs by up to 1.25 mm because the two carrier pivots differ (tolerance 1.3 mm, and it
is checked to differ by more than 0.5 mm somewhere, so the tolerance is not hiding a mapping
that is exact).
"""

from __future__ import annotations

import logging
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import yourdfpy
from conftest import SHARED_REFERENCE
from helpers import assert_close

from psm_model.cli.urdf import main as psm_urdf
from psm_model.description.meshes import (
    ENV_VARIABLE,
    INSTRUMENT_LINKS,
    JAW_HALVES,
    LFS_POINTER_HEADER,
    LINK_MESHES,
    PACKAGE_URI,
    MeshSource,
    all_meshes,
    apply_meshes,
    find_ros_package,
    localize_package_uris,
    locate_meshes,
)
from psm_model.errors import DescriptionError
from psm_model.backends.pinocchio import PsmModel

MESHES = SHARED_REFERENCE / "dvrk_model_meshes"
#: psm-model link -> the official URDF's link (its prefix PSM1_).
OFFICIAL_LINK = {name: "PSM1_" + visual.dvrk_link for name, visual in LINK_MESHES.items()}
OFFICIAL_LINK.update({half.link: "PSM1_" + half.visual.dvrk_link for half in JAW_HALVES})
FRAME_TOLERANCE = 2e-5
CARRIER_TOLERANCE = 1.3e-3


@pytest.fixture(scope="module")
def mesh_folder() -> Path:
    if not (MESHES / "arms").is_dir():
        pytest.skip(f"dVRK meshes not available: {MESHES} (needs ../shared/reference beside the repo)")
    return MESHES


@pytest.fixture(scope="module")
def meshed(full_psm, mesh_folder):
    return apply_meshes(full_psm.urdf_text, MeshSource(mesh_folder))


def _fake_meshes(folder: Path) -> Path:
    """A folder with the meshes folder's layout (empty files)."""
    for mesh in all_meshes():
        (folder / mesh).parent.mkdir(parents=True, exist_ok=True)
        (folder / mesh).write_bytes(b"solid fake\n")
    return folder


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def _visual_poses(urdf: yourdfpy.URDF, root: str) -> dict[str, list[tuple[str, np.ndarray]]]:
    """link -> [(mesh filename, pose of the visual frame in root)] for every mesh visual."""
    out = {}
    for link in urdf.robot.links:
        for visual in link.visuals:
            if visual.geometry.mesh is None:
                continue
            origin = np.eye(4) if visual.origin is None else visual.origin
            pose = urdf.get_transform(link.name, root) @ origin
            out.setdefault(link.name, []).append((visual.geometry.mesh.filename, pose))
    return out


# ----------------------------------------------------------------------------- finding the folder
def test_a_folder_is_found_by_each_convention(tmp_path):
    meshes = _fake_meshes(tmp_path / "dvrk_model" / "meshes")
    (tmp_path / "dvrk_model" / "package.xml").write_text("<package><name>dvrk_model</name></package>")
    assert locate_meshes(str(meshes), {}).folder == meshes
    # a dvrk_model checkout holding the meshes folder
    assert locate_meshes(str(tmp_path / "dvrk_model"), {}).folder == meshes
    found = locate_meshes(None, {ENV_VARIABLE: str(meshes)})
    assert (found.folder, found.found_by) == (meshes, f"${ENV_VARIABLE}")
    # ROS 1: the package two levels below a ROS_PACKAGE_PATH entry, beside another package
    workspace = tmp_path / "ws"
    (workspace / "src" / "other").mkdir(parents=True)
    (workspace / "src" / "other" / "package.xml").write_text("<package><name>other</name></package>")
    (workspace / "src" / "dvrk").mkdir()
    os.symlink(tmp_path / "dvrk_model", workspace / "src" / "dvrk" / "dvrk_model")
    found = locate_meshes(None, {"ROS_PACKAGE_PATH": f"/nonexistent{os.pathsep}{workspace}"})
    assert (found.folder.resolve(), found.found_by) == (meshes.resolve(), "ROS_PACKAGE_PATH")
    # ROS 2: <prefix>/share/dvrk_model/meshes
    prefix = tmp_path / "install"
    (prefix / "share").mkdir(parents=True)
    os.symlink(tmp_path / "dvrk_model", prefix / "share" / "dvrk_model")
    found = locate_meshes(None, {"AMENT_PREFIX_PATH": str(prefix)})
    assert (found.folder.resolve(), found.found_by) == (meshes.resolve(), "AMENT_PREFIX_PATH")
    # the environment variable comes before the ROS paths
    assert locate_meshes(None, {ENV_VARIABLE: str(meshes), "AMENT_PREFIX_PATH": str(prefix)}).found_by \
        == f"${ENV_VARIABLE}"
    # package URIs, with the files checked in the package found
    package = locate_meshes("package", {"AMENT_PREFIX_PATH": str(prefix)})
    assert package.package_uris and package.folder.resolve() == meshes.resolve()
    assert package.uri("arms/Classic/PSM/PSM_base.dae") == PACKAGE_URI + "arms/Classic/PSM/PSM_base.dae"
    assert locate_meshes(str(meshes), {}).uri("a/b.obj") == (meshes / "a" / "b.obj").resolve().as_uri()


def test_nothing_found_is_one_clear_error(tmp_path):
    with pytest.raises(DescriptionError, match=r"no dVRK meshes found: \$DVRK_MODEL_MESHES is not set"):
        locate_meshes(None, {"ROS_PACKAGE_PATH": str(tmp_path)})
    with pytest.raises(DescriptionError, match="is not a folder"):
        locate_meshes(str(tmp_path / "nowhere"), {})
    with pytest.raises(DescriptionError, match=r"\$DVRK_MODEL_MESHES: .* is not a folder"):
        locate_meshes(None, {ENV_VARIABLE: str(tmp_path / "nowhere")})
    with pytest.raises(DescriptionError, match="holds neither arms/ nor instruments/"):
        locate_meshes(str(tmp_path), {})
    with pytest.raises(DescriptionError, match="no dvrk_model package"):
        locate_meshes("package", {}, need_folder=True)
    assert find_ros_package({}) is None
    # psm-urdf writes unchecked package URIs when no package is found
    unchecked = locate_meshes("package", {})
    assert unchecked.folder is None and unchecked.problem("arms/Classic/PSM/PSM_base.dae") is None


def test_lfs_pointers_and_missing_files_keep_primitives_and_are_reported_once(full_psm, tmp_path, caplog):
    folder = _fake_meshes(tmp_path / "meshes")
    pointer = LFS_POINTER_HEADER + b"v1\noid sha256:0123\nsize 172912\n"
    (folder / LINK_MESHES["base_link"].mesh).write_bytes(pointer)
    (folder / JAW_HALVES[1].visual.mesh).unlink()
    with caplog.at_level(logging.WARNING, logger="psm_model.description.meshes"):
        result = apply_meshes(full_psm.urdf_text, MeshSource(folder))
    assert result.missing == {LINK_MESHES["base_link"].mesh: "a Git LFS pointer", JAW_HALVES[1].visual.mesh: "missing"}
    warnings = [r for r in caplog.records if r.levelno >= logging.WARNING]
    assert len(warnings) == 1, [r.getMessage() for r in warnings]
    message = warnings[0].getMessage()
    assert "PSM_base.dae (a Git LFS pointer)" in message and "tip_006_2.obj (missing)" in message
    assert "git lfs pull" in message
    root = ET.fromstring(result.text)
    links = {link.get("name"): link for link in root.findall("link")}
    original = {link.get("name"): link for link in ET.fromstring(full_psm.urdf_text).findall("link")}
    # the base keeps its primitive; the jaw keeps its one body's visual and gains no halves
    assert [ET.tostring(v) for v in links["base_link"].findall("visual")] \
        == [ET.tostring(v) for v in original["base_link"].findall("visual")]
    assert links["jaw_link"].find("visual/geometry/box") is not None
    assert not {h.link for h in JAW_HALVES} & set(links)
    assert links["yaw_link"].find("visual/geometry/mesh") is not None


# ----------------------------------------------------------------------------- the meshed URDF
def test_meshes_sit_where_dvrk_model_draws_them(meshed, official_urdf, mesh_folder, rng, tmp_path):
    ours = yourdfpy.URDF.load(str(_write(tmp_path / "ours.urdf", meshed.text)), load_meshes=False)
    theirs = yourdfpy.URDF.load(str(official_urdf), load_meshes=False)
    assert ours.actuated_joint_names == theirs.actuated_joint_names == ["yaw", "pitch", "insertion", "roll",
                                                                        "wrist_pitch", "wrist_yaw", "jaw"]
    lower = np.maximum([j.limit.lower for j in ours.actuated_joints], [j.limit.lower for j in theirs.actuated_joints])
    upper = np.minimum([j.limit.upper for j in ours.actuated_joints], [j.limit.upper for j in theirs.actuated_joints])
    samples = rng.uniform(lower, upper, size=(12, 7))
    samples[:2, 1] = lower[1], upper[1]  # the carrier's offset is largest at the pitch limits
    carrier_error = []
    for q in samples:
        ours.update_cfg(q)
        theirs.update_cfg(q)
        mine, official = _visual_poses(ours, "rcm_link"), _visual_poses(theirs, "world")
        assert set(mine) == set(OFFICIAL_LINK)
        for link, visuals in mine.items():
            ((filename, pose),) = visuals
            ((official_filename, official_pose),) = official[OFFICIAL_LINK[link]]
            relative = official_filename[len(PACKAGE_URI):]
            assert filename == (mesh_folder / relative).resolve().as_uri(), f"{link}: another mesh"
            assert_close(pose[:3, :3], official_pose[:3, :3], FRAME_TOLERANCE, what=f"{link} mesh orientation")
            error = np.linalg.norm(pose[:3, 3] - official_pose[:3, 3])
            if link == "carrier_link":
                carrier_error.append(error)
            else:
                assert error < FRAME_TOLERANCE, f"{link}: mesh {error:.2e} m from dvrk_model's at q = {q}"
    assert max(carrier_error) < CARRIER_TOLERANCE, f"carrier mesh {max(carrier_error):.2e} m off"
    assert max(carrier_error) > 0.5e-3, "the carrier pivots differ: the carrier mesh cannot sit exactly"


def test_mesh_scales_are_dvrk_models(meshed, official_urdf):
    def scales(text):
        out = {}
        for mesh in ET.fromstring(text).iter("mesh"):
            name = mesh.get("filename").rsplit("/", 1)[-1]
            out[name] = tuple(float(s) for s in mesh.get("scale", "1 1 1").split())
        return out

    assert scales(meshed.text) == scales(official_urdf.read_text())
    assert scales(meshed.text)["roll_4670.obj"] == (0.1, 0.1, 0.1)  # the OBJ files in decimetres


def test_jaw_halves_turn_by_half_the_jaw_each(meshed, tmp_path, rng):
    urdf = yourdfpy.URDF.load(str(_write(tmp_path / "ours.urdf", meshed.text)), load_meshes=False)
    for _ in range(5):
        q = rng.uniform(-1.0, 1.0, 7)
        urdf.update_cfg(q)
        for half in JAW_HALVES:
            pose = urdf.get_transform(half.link, "wrist_yaw_link")
            angle = np.arctan2(pose[1, 0], pose[0, 0])
            assert_close(angle, half.multiplier * q[6], 1e-12, what=f"{half.link} angle")
            assert_close(pose[:3, 3], np.zeros(3), 1e-15, what=f"{half.link} origin")
            assert_close(pose[:3, 2], [0, 0, 1], 1e-15, what=f"{half.link} axis")
    links = {link.name: link for link in urdf.robot.links}
    assert all(links[h.link].inertial is None for h in JAW_HALVES), "the halves must be massless"
    assert not links["jaw_link"].visuals and links["jaw_link"].inertial is not None


@pytest.mark.parametrize("key", [("full", "400006"), ("full", "420006"), ("simplified", "400006")])
def test_dynamics_are_unchanged_by_the_halves(psm_loader, key, mesh_folder, rng):
    plain = psm_loader(*key)
    meshed = PsmModel(apply_meshes(plain.urdf_text, MeshSource(mesh_folder)).text, source="meshed")
    assert meshed.nq == plain.nq == 7 and meshed.joint_names == plain.joint_names
    assert meshed.model.njoints == plain.model.njoints + 2  # the two halves, on mimic joints
    for _ in range(10):
        q = plain.random_configuration(rng)
        v, a = rng.normal(size=(2, plain.nv))
        assert_close(meshed.rnea(q, v, a), plain.rnea(q, v, a), 1e-12, what="rnea")
        assert_close(meshed.mass_matrix(q), plain.mass_matrix(q), 1e-12, what="mass matrix")
        assert_close(meshed.forward_kinematics(q), plain.forward_kinematics(q), 1e-15, what="tool tip")
    assert_close(meshed.total_mass(), plain.total_mass(), 1e-15, what="total mass")


def test_links_missing_from_a_variant_are_skipped(psm_loader, mesh_folder):
    simplified = psm_loader("simplified", "400006")
    result = apply_meshes(simplified.urdf_text, MeshSource(mesh_folder))
    links = {link.get("name"): link for link in ET.fromstring(result.text).findall("link")}
    assert "back_bar_link" not in links and links["pitch_link"].find("visual/geometry/cylinder") is not None
    assert links["yaw_link"].find("visual/geometry/mesh") is not None
    assert not result.missing


def test_prefixed_names(psm_loader, mesh_folder, tmp_path):
    from psm_model.description.render import render_urdf

    text = render_urdf(prefix="PSM2_", params="rbe501")
    result = apply_meshes(text, MeshSource(mesh_folder), prefix="PSM2_")
    urdf = yourdfpy.URDF.load(str(_write(tmp_path / "p.urdf", result.text)), load_meshes=False)
    assert {"PSM2_jaw_1_link", "PSM2_jaw_2_link"} <= set(urdf.link_map)
    assert urdf.joint_map["PSM2_jaw_1"].mimic.joint == "PSM2_jaw"
    assert len(_visual_poses(urdf, "PSM2_rcm_link")) == len(OFFICIAL_LINK)


# ----------------------------------------------------------------------------- psm-urdf --meshes
def test_package_uris_load_in_yourdfpy_through_a_package_map(mesh_folder, tmp_path, monkeypatch, caplog):
    # a ROS 2 install holding dvrk_model (its meshes folder the shared one)
    package = tmp_path / "install" / "share" / "dvrk_model"
    package.mkdir(parents=True)
    os.symlink(mesh_folder, package / "meshes")
    monkeypatch.setenv("AMENT_PREFIX_PATH", str(tmp_path / "install"))
    monkeypatch.delenv("ROS_PACKAGE_PATH", raising=False)
    out = tmp_path / "psm.urdf"
    with caplog.at_level(logging.WARNING):
        assert psm_urdf(["--meshes", "package", "--model", "full", "--params", "rbe501", "-o", str(out)]) == 0
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING], "the package's meshes were not found"
    text = out.read_text()
    filenames = [m.get("filename") for m in ET.fromstring(text).iter("mesh")]
    assert len(filenames) == len(all_meshes()) and all(f.startswith(PACKAGE_URI) for f in filenames)
    packages = {"dvrk_model": package}

    def package_map(fname: str) -> str:
        name, _, rest = fname[len("package://"):].partition("/")
        return str(packages[name] / rest)

    by_package = yourdfpy.URDF.load(str(out), filename_handler=package_map, build_scene_graph=True)
    direct = tmp_path / "direct.urdf"
    assert psm_urdf(["--meshes", str(mesh_folder), "--model", "full", "--params", "rbe501", "-o", str(direct)]) == 0
    by_file = yourdfpy.URDF.load(str(direct), build_scene_graph=True)
    assert len(by_package.scene.geometry) == len(by_file.scene.geometry) >= len(all_meshes())
    vertices = sum(len(g.vertices) for g in by_package.scene.geometry.values())
    assert vertices > 50_000, f"only {vertices} vertices: the meshes were not read"
    for q in (np.zeros(7), np.array([0.3, -0.4, 0.1, 0.5, 0.2, -0.3, 0.6])):
        by_package.update_cfg(q)
        by_file.update_cfg(q)
        assert_close(by_package.scene.bounds, by_file.scene.bounds, 1e-12, what="scene bounds")
    # the arm is about a metre long, the scene in metres (the decimetre OBJ files scaled)
    extent = np.ptp(by_package.scene.bounds, axis=0)
    assert 0.6 < extent.max() < 1.5, extent


def test_psm_urdf_meshes_from_the_environment(mesh_folder, tmp_path, monkeypatch):
    monkeypatch.setenv(ENV_VARIABLE, str(mesh_folder))
    out = tmp_path / "psm.urdf"
    assert psm_urdf(["--meshes", "-o", str(out)]) == 0
    assert (mesh_folder / "arms").resolve().as_uri() in out.read_text()


def test_psm_urdf_bad_meshes_folder(tmp_path, capsys):
    out = tmp_path / "psm.urdf"
    assert psm_urdf(["--meshes", str(tmp_path / "nowhere"), "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "nowhere" in err and "is not a folder" in err and "Traceback" not in err
    assert not out.exists()


def test_official_package_uris_point_at_a_folder(official_urdf, mesh_folder, tmp_path):
    folder = tmp_path / "meshes"
    for mesh in all_meshes():
        (folder / mesh).parent.mkdir(parents=True, exist_ok=True)
        os.symlink(mesh_folder / mesh, folder / mesh)
    (folder / JAW_HALVES[0].visual.mesh).unlink()
    result = localize_package_uris(official_urdf.read_text(), MeshSource(folder))
    assert result.missing == {JAW_HALVES[0].visual.mesh: "missing"}
    filenames = [m.get("filename") for m in ET.fromstring(result.text).iter("mesh")]
    assert filenames and not any(f.startswith("package://") for f in filenames)
    assert (folder / JAW_HALVES[0].visual.mesh).as_uri() not in filenames
    with pytest.raises(DescriptionError, match="a meshes folder is needed"):
        localize_package_uris(official_urdf.read_text(), MeshSource(None, package_uris=True))


def test_other_instruments_keep_their_primitives(full_psm, mesh_folder):
    result = apply_meshes(full_psm.urdf_text, MeshSource(mesh_folder), tool="999999")
    links = {link.get("name"): link for link in ET.fromstring(result.text).findall("link")}
    for name in INSTRUMENT_LINKS:
        assert links[name].find("visual/geometry/mesh") is None, name
    assert not {h.link for h in JAW_HALVES} & set(links)
    assert links["carrier_link"].find("visual/geometry/mesh") is not None
    assert set(result.used) == {v.mesh for k, v in LINK_MESHES.items() if k not in INSTRUMENT_LINKS}


def test_the_hand_written_backend_reads_the_meshed_urdf_unchanged(full_psm, mesh_folder, tmp_path, rng):
    from psm_model.backends.poe.model import PoeModel
    from psm_model.backends import load_model

    path = _write(tmp_path / "meshed.urdf", apply_meshes(full_psm.urdf_text, MeshSource(mesh_folder)).text)
    meshed, plain = PoeModel.from_urdf(path), load_model(backend="poe", params="rbe501")
    assert meshed.nq == plain.nq == 7
    q = plain.random_configuration(rng, 8)
    v, a = rng.normal(size=(2, 8, plain.nv))
    assert_close(meshed.rnea(q, v, a), plain.rnea(q, v, a), 1e-12, what="PoE rnea")
    assert_close(meshed.mass_matrix(q), plain.mass_matrix(q), 1e-12, what="PoE mass matrix")
    # and Pinocchio on the meshed URDF agrees with the hand-written module on it
    pinocchio = PsmModel(path.read_text(), source=str(path))
    assert_close(pinocchio.rnea(q, v, a), meshed.rnea(q, v, a), 1e-9, what="Pinocchio vs PoE rnea on the meshed URDF")


def test_the_si_arm_and_a_snake_wrist_keep_their_primitives(psm_loader, mesh_folder):
    from psm_model.description.render import render_urdf

    si = apply_meshes(render_urdf(arm="si", params="rbe501"), MeshSource(mesh_folder), tool="400006", arm="si")
    links = {link.get("name"): link for link in ET.fromstring(si.text).findall("link")}
    for name in (set(LINK_MESHES) - INSTRUMENT_LINKS) & set(links):
        assert links[name].find("visual/geometry/mesh") is None, name
    for name in ("pitch1_bar_link", "pitch2_bar_link", "pitch3_bar_link"):  # the Si's bars: no Classic mesh
        assert links[name].find("visual/geometry/mesh") is None and links[name].find("visual/geometry/cylinder") is not None
    assert links["roll_link"].find("visual/geometry/mesh") is not None
    assert {h.link for h in JAW_HALVES} <= set(links)
    # a jaw that hangs on another link than wrist_yaw_link gets no halves (they would be misplaced)
    text = render_urdf(params="rbe501").replace('<parent link="wrist_yaw_link"/>\n    <child link="jaw_link"/>',
                                 '<parent link="wrist_pitch_link"/>\n    <child link="jaw_link"/>')
    assert 'parent link="wrist_pitch_link"/>\n    <child link="jaw_link"' in text
    moved = apply_meshes(text, MeshSource(mesh_folder))
    assert not {h.link for h in JAW_HALVES} & {link.get("name") for link in ET.fromstring(moved.text).findall("link")}
