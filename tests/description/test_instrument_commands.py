"""Every command takes any catalogued ``--tool PART`` and ``--arm si``, and the dynamics of the
new structures (snake wrists, the stapler, the Si arm) agree between the two backends."""

from __future__ import annotations


import numpy as np
import pytest

from helpers import assert_close
from psm_model import load_model
from psm_model.io import read_joint_trajectory


@pytest.mark.parametrize("part, arm", [("400117", "classic"), ("410298", "si"), ("420093-geared", "si")])
def test_pinocchio_and_poe_agree_on_the_dynamics(part, arm, rng):
    """RNEA, the mass matrix and C v (the Coriolis matrix itself is not unique) of the
    Pinocchio model (mimic=True and its workarounds) against the hand-written PoE/RNE backend
    (its own URDF parse), to 1e-10 (N m, kg m^2)."""
    pin_model = load_model("full", tool=part, arm=arm, params="rbe501")
    poe_model = load_model("full", tool=part, arm=arm, backend="poe", params="rbe501")
    q = pin_model.random_configuration(rng, 8)
    v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
    assert_close(pin_model.rnea(q, v, a), poe_model.rnea(q, v, a), atol=1e-10, what=f"{part}/{arm} rnea")
    assert_close(pin_model.mass_matrix(q), poe_model.mass_matrix(q), atol=1e-10, what=f"{part}/{arm} M")
    assert_close(np.einsum("nij,nj->ni", pin_model.coriolis_matrix(q, v), v),
                 np.einsum("nij,nj->ni", poe_model.coriolis_matrix(q, v), v), atol=1e-10, what=f"{part}/{arm} C v")


def test_every_command_takes_a_catalogued_tool_and_the_si_arm(tmp_path, capsys):
    """psm-urdf, psm-ik, psm-id and psm-view with a snake-wrist tool on the Si arm: each exits 0
    and its output is that variant's (the URDF has the mimic wrist, the joints reach the
    circle on that model, the efforts are its RNEA, the view draws its links)."""
    from psm_model.cli import id as psm_id
    from psm_model.cli import ik as psm_ik
    from psm_model.cli import urdf as psm_urdf
    from psm_model.cli import view as psm_view
    from psm_model import trajectory

    urdf, joints, efforts, html = (tmp_path / name for name in ("psm.urdf", "j.csv", "e.csv", "v.html"))
    assert psm_urdf.main(["--tool", "400143", "--arm", "si", "--params", "rbe501", "-o", str(urdf)]) == 0
    assert '<mimic joint="wrist_yaw" multiplier="1"' in urdf.read_text()
    assert psm_ik.main(["circle", "--tool", "400143", "--arm", "si", "--samples", "8", "--jaw", "0.1",
                        "-o", str(joints)]) == 0
    model = load_model("full", tool="400143", arm="si", params="rbe501")
    path = read_joint_trajectory(joints)
    assert_close(model.forward_kinematics(path.q)[:, :3, 3], trajectory.circle(samples=8).position, atol=1e-10,
                 what="circle on the Si arm with 400143")
    assert psm_id.main([str(joints), "--tool", "400143", "--arm", "si", "--gravity-only", "--params", "rbe501",
                        "-o", str(efforts)]) == 0
    header = efforts.read_text().splitlines()[0].split(",")
    data = np.loadtxt(efforts, delimiter=",", skiprows=1)
    columns = [header.index(name) for name in model.joint_names]
    assert_close(data[:, columns], model.gravity_torque(path.q), atol=1e-12, what="psm-id g(q), 400143 on the Si arm")
    assert psm_view.main([str(joints), "--tool", "400143", "--arm", "si", "--html", str(html)]) == 0
    assert html.stat().st_size > 0
    capsys.readouterr()
    # what the view draws for this model: the snake wrist's links have their shapes, at the links
    from psm_model.viewer.geometry import ArmGeometry

    arm = ArmGeometry(model)
    poses = dict(zip(arm.names, arm.placements(path.q[3])))
    links = model.link_poses(path.q[3])
    for link in ("wrist_yaw2_link", "wrist_pitch2_link"):
        shown = [name for name in arm.names if name.startswith(link + "_")]
        assert shown, f"no shape of {link}"
        assert_close(poses[shown[0]][:3, 3], links[link][:3, 3], atol=1e-12, what=f"{link} shape at the link")


def test_list_tools_and_an_unknown_part(capsys):
    from psm_model.cli import urdf as psm_urdf
    from psm_model.description.instruments import available_instruments

    assert psm_urdf.main(["--list-tools"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert [line.split()[0] for line in lines] == list(available_instruments())
    assert "400117         Classic  snake     5mm Needle Driver (NEEDLE_DRIVER_400117.json)" in lines
    with pytest.raises(SystemExit) as exit_info:
        psm_urdf.main(["--tool", "999"])
    assert exit_info.value.code == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "unknown tool '999'; valid choices: 400001, 400003" in error


@pytest.mark.parametrize("part, arm", [("400117", "si"), ("410298", "classic")])
def test_mujoco_takes_the_new_structures(part, arm, rng):
    """The MJCF of a snake wrist (its mimic rows as joint equalities) and of the stapler, on
    either arm: MuJoCo's FK of both tip frames and its inverse dynamics equal Pinocchio's
    (1e-12 m, 1e-10 N m)."""
    from psm_model.backends.mujoco import MujocoModel
    from psm_model.backends.registry import mujoco_available as available

    if not available():
        pytest.skip("the mujoco package is not installed")
    pin_model = load_model("full", tool=part, arm=arm, params="rbe501")
    mujoco_model = MujocoModel.from_variant("full", tool=part, arm=arm, params="rbe501")
    q = pin_model.random_configuration(rng, 6)
    v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
    for frame in ("tool_tip_link", "tool_cp_link"):
        assert_close(mujoco_model.forward_kinematics(q, frame), pin_model.forward_kinematics(q, frame), atol=1e-12,
                     what=f"{part}/{arm} MuJoCo FK of {frame}")
    assert_close(mujoco_model.rnea(q, v, a), pin_model.rnea(q, v, a), atol=1e-10, what=f"{part}/{arm} MuJoCo rnea")
