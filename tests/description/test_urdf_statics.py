"""The description's statics (psm_model.description.urdf_statics) against Pinocchio's RNEA.

The holding efforts of every body of a rendered URDF, read from the URDF alone, equal the
Pinocchio backend's gravity efforts (``rnea(q, 0, 0)``) on every variant, prefix included; the
set-to-body map (psm_model.description.link_bodies) reproduces the set's own efforts.
"""

from __future__ import annotations

import numpy as np
import pytest

from helpers import assert_close
from psm_model import load_model
from psm_model.description.link_bodies import link_bodies
from psm_model.description.params import PARAMETER_LINKS
from psm_model.description.render import render_urdf
from psm_model.description.urdf_statics import holding_efforts, link_poses, parse_chain
from psm_model.errors import DescriptionError

VARIANTS = [("full", "classic", ""), ("simplified", "classic", ""), ("full", "si", "PSM2_"), ("simplified", "si", "")]


@pytest.mark.parametrize(("model", "arm", "prefix"), VARIANTS)
def test_holding_efforts_equal_pinocchio_gravity(model, arm, prefix):
    psm = load_model(model, params="wpi2018", arm=arm, prefix=prefix, gravity=(1.0, -4.0, -8.5))
    chain = parse_chain(render_urdf(model, params="wpi2018", arm=arm, prefix=prefix), "rendered")
    q = psm.random_configuration(np.random.default_rng(7), 200)
    poses = link_poses(chain, {name: q[:, k] for k, name in enumerate(psm.joint_names)}, len(q))
    loads = {link: (mass, mass * com) for link, (mass, com) in chain.inertials.items() if mass > 0}
    efforts = holding_efforts(chain, poses, -np.asarray(psm.gravity), loads, psm.joint_names)
    assert_close(efforts, psm.gravity_torque(q), atol=1e-12, rtol=0.0)


@pytest.mark.parametrize(("model", "arm", "prefix"), VARIANTS)
def test_set_links_carried_by_their_bodies_give_the_sets_efforts(model, arm, prefix):
    psm = load_model(model, params="wpi2018", arm=arm, prefix=prefix)
    chain = parse_chain(psm.urdf_text, "rendered")
    carriers = link_bodies(chain, prefix)
    from psm_model.description.parameter_files import load_parameter_set

    links = load_parameter_set("wpi2018").links
    loads = {}
    for link in PARAMETER_LINKS:
        m, h = links[link].mass, links[link].mass * links[link].com
        for body, fraction, offset in carriers[link]:
            loads[body] = (fraction * m, fraction * (h - m * offset))
    q = psm.random_configuration(np.random.default_rng(8), 100)
    poses = link_poses(chain, {name: q[:, k] for k, name in enumerate(psm.joint_names)}, len(q))
    efforts = holding_efforts(chain, poses, -np.asarray(psm.gravity), loads, psm.joint_names)
    assert_close(efforts, psm.gravity_torque(q), atol=1e-12, rtol=0.0)
    bars = {"classic": 5, "si": 3}[arm] if model == "full" else 0  # the Classic's five bars, the Si's three
    assert len(carriers["pitch_link"]) == max(bars, 1)
    assert sum(len(c) for c in carriers.values()) == len(PARAMETER_LINKS) - 1 + max(bars, 1)


def test_a_mimic_chain_is_followed_and_a_loop_refused():
    urdf = """<robot name="r"><link name="a"/><link name="b"><inertial><mass value="2"/>
      <origin xyz="1 0 0"/></inertial></link><link name="c"><inertial><mass value="1"/><origin xyz="1 0 0"/>
      </inertial></link>
      <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1"/></joint>
      <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="1 0 0"/>
        <axis xyz="0 0 1"/><mimic joint="j1" multiplier="-2" offset="0.5"/></joint></robot>"""
    chain = parse_chain(urdf, "two.urdf")
    assert chain.driver("j2") == ("j1", -2.0, 0.5)
    q1 = np.array([0.3])
    poses = link_poses(chain, {"j1": q1}, 1)
    angle_c = q1[0] + (-2 * q1[0] + 0.5)
    assert_close(poses["c"][0, :2, 3], [np.cos(q1[0]), np.sin(q1[0])], atol=1e-15)
    # potential energy U = g (2 y_b + y_c), efforts dU/dq1 by hand: the chain rule through the mimic
    g = 9.81
    dyc = np.cos(q1[0]) + np.cos(angle_c) * (1 - 2)
    expected = g * (2 * np.cos(q1[0]) + dyc)
    efforts = holding_efforts(chain, poses, [0.0, g, 0.0], {"b": (2.0, np.array([2.0, 0, 0])),
                                                         "c": (1.0, np.array([1.0, 0, 0]))}, ["j1"])
    assert efforts[0, 0] == pytest.approx(expected, abs=1e-12)
    looped = urdf.replace('<mimic joint="j1"', '<mimic joint="j2"')
    with pytest.raises(DescriptionError, match="mimic chain"):
        parse_chain(looped, "loop.urdf").driver("j2")
