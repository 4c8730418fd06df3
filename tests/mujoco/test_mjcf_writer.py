"""The MJCF writer: the file MuJoCo loads, exact numbers, the parallelogram as equalities, refusals."""

from __future__ import annotations

import logging
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from psm_model import render_urdf
from psm_model.errors import DescriptionError, InvalidValueError
from psm_model.mjcf import (
    EQUALITY_SOLIMP,
    mjcf_text,
    rpy_to_quaternion,
    urdf_to_mjcf,
)

VARIANTS = [(model, tool, prefix) for model in ("full", "simplified") for tool in ("400006", "420006")
            for prefix in ("", "PSM2_")]
MIMICS = {"pitch_front_bar": 1.0, "pitch_bottom_bar": -1.0, "pitch_top_bar": -1.0, "pitch_carrier": 1.0}


def _urdf_inertials(urdf: ET.Element) -> dict[str, tuple[list[float], float, list[float]]]:
    out = {}
    for link in urdf.findall("link"):
        inertial = link.find("inertial")
        if inertial is None:
            continue
        xyz = [float(v) for v in inertial.find("origin").get("xyz").split()]
        tensor = inertial.find("inertia")
        out[link.get("name")] = (xyz, float(inertial.find("mass").get("value")),
                                 [float(tensor.get(k)) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")])
    return out


@pytest.mark.parametrize("model, tool, prefix", VARIANTS)
def test_the_file_loads_from_a_path_with_the_structure_asked_for(model, tool, prefix, tmp_path, mujoco):
    path = tmp_path / "psm.xml"
    path.write_text(mjcf_text(model, tool=tool, prefix=prefix, params="rbe501"))
    m = mujoco.MjModel.from_xml_path(str(path))
    assert m.nu == 7
    assert m.neq == (4 if model == "full" else 0)
    assert m.njnt == (11 if model == "full" else 7)
    assert m.opt.timestep == 0.001
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert m.opt.gravity.tolist() == [0.0, 0.0, -9.81]
    for body in ("rcm_link", "tool_tip_link"):
        assert mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, prefix + body) > 0, body
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, prefix + "tool_tip")
    assert site >= 0 and m.site_bodyid[site] == mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, prefix + "tool_tip_link")
    # the root is welded to the world (a fixed base)
    root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, prefix + "rcm_link")
    assert m.body_parentid[root] == 0 and m.body_jntnum[root] == 0
    key = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "home")
    assert key >= 0 and not np.any(m.key_qpos[key])
    # visuals collide with nothing
    assert m.ngeom > 0 and not np.any(m.geom_contype) and not np.any(m.geom_conaffinity)


def test_the_full_model_has_the_four_parallelogram_equalities(mujoco):
    text = mjcf_text("full", params="rbe501")
    m = mujoco.MjModel.from_xml_string(text)
    assert m.neq >= 4, "the exported parallelogram has fewer than four equality constraints"
    def name(kind, i):
        return mujoco.mj_id2name(m, kind, i)

    found = {}
    for e in range(m.neq):
        assert m.eq_type[e] == mujoco.mjtEq.mjEQ_JOINT
        mimic = name(mujoco.mjtObj.mjOBJ_JOINT, m.eq_obj1id[e])
        assert name(mujoco.mjtObj.mjOBJ_JOINT, m.eq_obj2id[e]) == "pitch"
        found[mimic] = m.eq_data[e, :5].tolist()
        assert m.eq_solref[e].tolist() == [2 * m.opt.timestep, 1.0]
        assert m.eq_solimp[e].tolist() == list(EQUALITY_SOLIMP)
        assert m.jnt_limited[m.eq_obj1id[e]] == 0, f"{mimic} carries a range"
    assert found == {joint: [0.0, multiplier, 0.0, 0.0, 0.0] for joint, multiplier in MIMICS.items()}
    # pitch's motor drives the back-bar joint, the one the URDF calls pitch
    pitch_motor = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "pitch")
    joint = m.actuator_trnid[pitch_motor, 0]
    assert name(mujoco.mjtObj.mjOBJ_JOINT, joint) == "pitch"
    assert name(mujoco.mjtObj.mjOBJ_BODY, m.jnt_bodyid[joint]) == "back_bar_link"
    assert m.jnt_range[joint].tolist() == [-0.925025, 0.925025] and m.jnt_limited[joint]
    # every motor is a plain effort: gear 1, no control or force limits
    assert np.all(m.actuator_gear[:, 0] == 1.0) and not np.any(m.actuator_ctrllimited)
    assert not np.any(m.actuator_forcelimited)
    # the constraint comment says why the settings are what they are
    assert "solref 0.02 1" in text and "2 timesteps" in text


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_inertials_are_copied_exactly(model, mujoco):
    urdf = ET.fromstring(render_urdf(model, params="rbe501"))
    mjcf = ET.fromstring(mjcf_text(model, params="rbe501"))
    compiler = mjcf.find("compiler")
    assert compiler.attrib == {"angle": "radian", "autolimits": "true", "inertiafromgeom": "false"}
    expected = _urdf_inertials(urdf)
    written = {}
    for body in mjcf.iter("body"):
        inertial = body.find("inertial")
        if inertial is not None:
            written[body.get("name")] = ([float(v) for v in inertial.get("pos").split()],
                                         float(inertial.get("mass")),
                                         [float(v) for v in inertial.get("fullinertia").split()])
    assert written == expected  # float equality: every number printed round-trip
    m = mujoco.MjModel.from_xml_string(ET.tostring(mjcf, encoding="unicode"))
    for link, (_, mass, tensor) in expected.items():
        body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, link)
        assert m.body_mass[body] == mass, link
        assert abs(m.body_inertia[body].sum() - sum(tensor[:3])) <= 1e-15, link  # the trace is invariant


def test_every_number_reads_back_to_the_urdf_double():
    urdf = ET.fromstring(render_urdf("full", params="rbe501"))
    mjcf = ET.fromstring(mjcf_text("full", params="rbe501"))
    joints = {j.get("name"): j for j in urdf.findall("joint")}
    for body in mjcf.iter("body"):
        joint = next((j for j in joints.values() if j.find("child").get("link") == body.get("name")), None)
        if joint is None:
            continue
        xyz = [float(v) for v in joint.find("origin").get("xyz").split()]
        assert [float(v) for v in body.get("pos", "0 0 0").split()] == xyz
        rpy = [float(v) for v in joint.find("origin").get("rpy").split()]
        if any(rpy):
            assert [float(v) for v in body.get("quat").split()] == rpy_to_quaternion(rpy).tolist()
    for element in mjcf.iter():
        for value in element.attrib.values():
            for token in value.split():
                try:
                    number = float(token)
                except ValueError:
                    continue
                assert repr(number) == token or token in ("0", "1", "2"), f"{token!r} is not repr-printed"


def test_rpy_quaternion_matches_the_urdf_rotation():
    rng = np.random.default_rng(3)
    for rpy in rng.uniform(-np.pi, np.pi, size=(20, 3)):
        r, p, y = rpy
        Rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
        Ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
        Rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
        w, x, yq, z = rpy_to_quaternion(rpy)
        R = np.array([[1 - 2 * (yq * yq + z * z), 2 * (x * yq - z * w), 2 * (x * z + yq * w)],
                      [2 * (x * yq + z * w), 1 - 2 * (x * x + z * z), 2 * (yq * z - x * w)],
                      [2 * (x * z - yq * w), 2 * (yq * z + x * w), 1 - 2 * (x * x + yq * yq)]])
        assert np.abs(R - Rz @ Ry @ Rx).max() < 1e-15


def test_gravity_and_timestep_are_written(mujoco):
    m = mujoco.MjModel.from_xml_string(mjcf_text("simplified", gravity=(0.1, -0.2, 9.81), timestep=0.0005))
    assert m.opt.gravity.tolist() == [0.1, -0.2, 9.81]
    assert m.opt.timestep == 0.0005


def _yaw_link_inertia(urdf_text: str, ixx: str, iyy: str, izz: str) -> str:
    before = '<inertia ixx="0.002458" ixy="0.0" ixz="0.0" iyy="0.002458" iyz="0.0" izz="0.00015"/>'
    assert before in urdf_text
    return urdf_text.replace(before, f'<inertia ixx="{ixx}" ixy="0.0" ixz="0.0" iyy="{iyy}" iyz="0.0" izz="{izz}"/>')


@pytest.mark.parametrize("ixx, iyy, izz, fragment", [
    ("0.001", "0.0001", "0.00015", "triangle inequality"),
    ("0.002458", "-0.001", "0.00015", "not positive definite"),
    ("0.0", "0.0", "0.0", "not positive definite"),
])
def test_an_inertia_mujoco_refuses_is_an_error_naming_the_link(ixx, iyy, izz, fragment, mujoco):
    urdf = _yaw_link_inertia(render_urdf("simplified", params="rbe501"), ixx, iyy, izz)
    with pytest.raises(DescriptionError, match=rf"link 'yaw_link': .*{fragment}"):
        urdf_to_mjcf(urdf)
    # and MuJoCo does refuse that inertia: put it into a file the writer accepted
    good = mjcf_text("simplified", params="rbe501")
    bad = good.replace('fullinertia="0.002458 0.002458 0.00015 0.0 0.0 0.0"',
                       f'fullinertia="{ixx} {iyy} {izz} 0.0 0.0 0.0"')
    assert bad != good
    with pytest.raises(ValueError):
        mujoco.MjModel.from_xml_string(bad)


def test_a_negative_mass_is_refused():
    urdf = render_urdf("simplified", params="rbe501").replace('<mass value="5.0"/>', '<mass value="-5.0"/>', 1)
    with pytest.raises(DescriptionError, match="link 'yaw_link': negative mass"):
        urdf_to_mjcf(urdf)


def test_a_moving_link_without_inertial_is_refused():
    text = render_urdf("simplified", params="rbe501")
    start = text.index("<inertial>", text.index('<link name="yaw_link">'))
    end = text.index("</inertial>", start) + len("</inertial>")
    with pytest.raises(DescriptionError, match="link 'yaw_link' moves but has no <inertial>"):
        urdf_to_mjcf(text[:start] + text[end:])


@pytest.mark.parametrize("text, fragment", [
    ("<robot", "not valid XML"),
    ("<sdf/>", "not <robot>"),
    ('<robot name="r"><link name="a"/><link name="b"/></robot>', "one root link"),
    (('<robot name="r"><link name="a"/><joint name="j" type="floating"><parent link="a"/><child link="a"/>'
      '</joint></robot>'), "type 'floating'"),
])
def test_malformed_urdfs_are_one_line_errors(text, fragment):
    with pytest.raises(DescriptionError, match=fragment) as info:
        urdf_to_mjcf(text)
    assert "\n" not in str(info.value)


def test_bad_gravity_and_timestep_are_refused():
    with pytest.raises(InvalidValueError, match="gravity"):
        mjcf_text("simplified", gravity=(0.0, float("nan"), 1.0))
    with pytest.raises(InvalidValueError, match="timestep"):
        mjcf_text("simplified", timestep=0.0, params="rbe501")


def test_actuation_goes_on_the_joints(mujoco):
    actuation = {"yaw": {"armature": 0.01, "damping": 0.2, "frictionloss": 0.03}, "insertion": {"damping": 1.5}}
    m = mujoco.MjModel.from_xml_string(urdf_to_mjcf(render_urdf("full", params="rbe501"), actuation=actuation))
    yaw = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "yaw")]
    insertion = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "insertion")]
    assert (m.dof_armature[yaw], m.dof_damping[yaw], m.dof_frictionloss[yaw]) == (0.01, 0.2, 0.03)
    assert m.dof_damping[insertion] == 1.5
    others = np.setdiff1d(np.arange(m.nv), [yaw, insertion])
    assert not np.any(m.dof_armature[others]) and not np.any(m.dof_damping[others])
    with pytest.raises(InvalidValueError, match="joint 'yaw': damping"):
        urdf_to_mjcf(render_urdf("full", params="rbe501"), actuation={"yaw": {"damping": -1.0}})


_TETRAHEDRON = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], dtype=float)
_FACES = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]


def _binary_stl(path):
    """A tetrahedron as a binary STL (MuJoCo reads binary STL only)."""
    payload = bytearray(80) + struct.pack("<I", len(_FACES))
    for face in _FACES:
        payload += struct.pack("<3f", 0.0, 0.0, 0.0)
        for vertex in face:
            payload += struct.pack("<3f", *_TETRAHEDRON[vertex])
        payload += struct.pack("<H", 0)
    path.write_bytes(bytes(payload))


def _obj(path):
    lines = [f"v {x} {y} {z}" for x, y, z in _TETRAHEDRON] + [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in _FACES]
    path.write_text("\n".join(lines) + "\n")


def test_stl_and_obj_meshes_become_assets_with_their_scale_and_other_formats_are_skipped(tmp_path, caplog, mujoco):
    (tmp_path / "meshes").mkdir()
    _binary_stl(tmp_path / "meshes" / "part.stl")
    _obj(tmp_path / "meshes" / "part.obj")
    urdf = render_urdf("simplified", params="rbe501")
    anchor = '<link name="yaw_link">'
    visuals = ('<visual><geometry><mesh filename="meshes/part.stl" scale="0.001 0.002 0.003"/></geometry></visual>'
               '<visual><geometry><mesh filename="package://dvrk_model/meshes/part.obj"/></geometry></visual>'
               '<visual><geometry><mesh filename="meshes/part.dae"/></geometry></visual>')
    urdf = urdf.replace(anchor, anchor + visuals)
    with caplog.at_level(logging.INFO, logger="psm_model.mjcf"):
        text = urdf_to_mjcf(urdf, base_directory=tmp_path, package_directories={"dvrk_model": tmp_path})
    skipped = [r.getMessage() for r in caplog.records if "skipped" in r.getMessage()]
    assert len(skipped) == 1 and "part.dae" in skipped[0]
    mjcf = ET.fromstring(text)
    meshes = mjcf.find("asset").findall("mesh")
    assert [(mesh.get("file"), mesh.get("scale")) for mesh in meshes] == [
        (str(tmp_path / "meshes" / "part.stl"), "0.001 0.002 0.003"), (str(tmp_path / "meshes" / "part.obj"), None)]
    m = mujoco.MjModel.from_xml_string(text)
    assert m.nmesh == 2
    yaw = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "yaw_link")
    mesh_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == yaw and m.geom_type[g] == mujoco.mjtGeom.mjGEOM_MESH]
    assert len(mesh_geoms) == 2
    assert not np.any(m.geom_contype) and not np.any(m.geom_conaffinity)
    # the mass and inertia are the inertial's, not the meshes' (inertiafromgeom is off)
    assert m.body_mass[yaw] == 5.0
    # without base_directory a relative mesh path stays relative: the file loads from beside it
    from psm_model.backends.mujoco import MujocoModel

    relative = urdf_to_mjcf(urdf.replace('<visual><geometry><mesh filename="package://dvrk_model/meshes/part.obj"/>'
                                         '</geometry></visual>', ""))
    assert 'file="meshes/part.stl"' in relative
    (tmp_path / "psm.xml").write_text(relative)
    loaded = MujocoModel.from_xml(tmp_path / "psm.xml")
    assert loaded.mj_model.nmesh == 1 and loaded.joint_names[0] == "yaw"


def test_the_writer_needs_no_mujoco():
    code = ("import sys; sys.modules['mujoco'] = None\n"
            "from psm_model.mjcf import mjcf_text\n"
            "text = mjcf_text('full')\n"
            "assert text.count('_mimics_pitch') == 4 and sys.modules['mujoco'] is None\n"
            "print(len(text))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 0, result.stderr
    assert int(result.stdout) > 1000


@pytest.mark.parametrize("izz, accepted", [("0.004916", True), ("0.0049160000001", False)])
def test_the_triangle_inequality_boundary_is_mujocos(izz, accepted, mujoco):
    """A + B = C exactly (a flat plate) loads; 2e-11 relative beyond it MuJoCo and the writer refuse."""
    urdf = _yaw_link_inertia(render_urdf("simplified", params="rbe501"), "0.002458", "0.002458", izz)
    if accepted:
        mujoco.MjModel.from_xml_string(urdf_to_mjcf(urdf))
    else:
        with pytest.raises(DescriptionError, match="triangle inequality"):
            urdf_to_mjcf(urdf)
        bad = mjcf_text("simplified", params="rbe501").replace('fullinertia="0.002458 0.002458 0.00015 0.0 0.0 0.0"',
                                              f'fullinertia="0.002458 0.002458 {izz} 0.0 0.0 0.0"')
        with pytest.raises(ValueError, match="A \\+ B >= C"):
            mujoco.MjModel.from_xml_string(bad)


def test_the_official_kinematic_urdf_is_refused_naming_its_first_massless_link(official_urdf):
    """dvrk_model's URDF has no inertials: MuJoCo refuses massless moving bodies, so the writer
    says which link first (rather than invent a mass)."""
    with pytest.raises(DescriptionError, match=r"link 'PSM1_yaw_link' moves but has no <inertial>"):
        urdf_to_mjcf(official_urdf.read_text(), source=str(official_urdf))
