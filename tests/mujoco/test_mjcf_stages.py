"""The MJCF writer's stages on their own: parse (URDF -> links, joints, inertials, visuals),
build (that -> the MJCF element tree), write (tree -> text), checked against the whole.

Independent references: the URDF's own XML (read here with ElementTree) for the parse stage,
and :func:`psm_model.mjcf.urdf_to_mjcf` for build + write (byte for byte). No MuJoCo needed.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import pytest

from psm_model import render_urdf
from psm_model.description.render import variant_urdf
from psm_model.description.variant import as_variant
from psm_model.errors import DescriptionError
from psm_model.mjcf import (
    _build_mjcf,
    _checked_actuation,
    _parse_urdf_model,
    _write_mjcf,
    joint_actuation,
    urdf_to_mjcf,
)

VARIANTS = [(model, tool, prefix, params) for model in ("full", "simplified") for tool in ("400006", "420006")
            for prefix in ("", "PSM2_") for params in (None, "wpi2018")]


def _variant_urdf(model, tool, prefix, params):
    variant = as_variant(model, tool=tool, prefix=prefix, **({} if params is None else {"params": params}))
    return variant, variant_urdf(variant)[1]


@pytest.mark.parametrize("model", ["full", "simplified"])
def test_parse_gives_the_urdfs_links_and_joints(model):
    text = render_urdf(model)
    urdf = ET.fromstring(text)
    parsed = _parse_urdf_model(text, "test")
    assert list(parsed.links) == [link.get("name") for link in urdf.findall("link")]
    assert [j.name for j in parsed.joints] == [j.get("name") for j in urdf.findall("joint")]
    assert [(j.parent, j.child, j.kind) for j in parsed.joints] == [
        (j.find("parent").get("link"), j.find("child").get("link"), j.get("type")) for j in urdf.findall("joint")]
    children = {j.find("child").get("link") for j in urdf.findall("joint")}
    assert [parsed.root] == [name for name in parsed.links if name not in children]
    assert set(parsed.child_of) == children
    mimics = {j.get("name"): j.find("mimic").get("joint") for j in urdf.findall("joint") if j.find("mimic") is not None}
    assert {j.name: j.mimic[0] for j in parsed.joints if j.mimic is not None} == mimics
    for link in urdf.findall("link"):
        name = link.get("name")
        assert (parsed.inertials[name] is None) == (link.find("inertial") is None)
        assert len(parsed.visuals[name]) == len(link.findall("visual"))
    assert parsed.name == urdf.get("name")


@pytest.mark.parametrize("model, tool, prefix, params", VARIANTS)
def test_build_and_write_of_parse_is_urdf_to_mjcf_byte_for_byte(model, tool, prefix, params):
    variant, text = _variant_urdf(model, tool, prefix, params)
    parameter_set = variant.resolved_parameter_set()
    actuation, notes = ({}, []) if parameter_set.actuation is None else joint_actuation(parameter_set.actuation,
                                                                                         prefix)
    options = dict(gravity=(0.0, 0.0, -9.81), timestep=0.002, actuation=actuation, actuation_notes=notes)
    whole = urdf_to_mjcf(text, source="stages", **options)
    tree = _build_mjcf(_parse_urdf_model(text, "stages"), **dict(options, actuation=_checked_actuation(actuation)))
    assert _write_mjcf(tree) == whole


def test_build_makes_one_body_per_link_and_one_joint_per_movable_joint():
    text = render_urdf("full", prefix="PSM1_")
    parsed = _parse_urdf_model(text)
    tree = _build_mjcf(parsed)
    assert [b.get("name") for b in tree.iter("body")] != []
    assert {b.get("name") for b in tree.iter("body")} == set(parsed.links)
    movable = {j.name for j in parsed.joints if j.kind != "fixed"}
    assert {j.get("name") for j in tree.find("worldbody").iter("joint")} == movable
    assert tree.find("worldbody/body").get("name") == parsed.root
    assert {m.get("joint") for m in tree.iter("motor")} == {j.name for j in parsed.joints
                                                           if j.kind != "fixed" and j.mimic is None}
    assert len(tree.find("equality")) == sum(j.mimic is not None for j in parsed.joints)


def test_write_is_the_tree_as_text_and_repeatable():
    tree = _build_mjcf(_parse_urdf_model(render_urdf("simplified")))
    first = _write_mjcf(tree)
    assert first.endswith("</mujoco>\n")
    assert _write_mjcf(tree) == first
    elements = [e for e in tree.iter() if isinstance(e.tag, str)]  # comments aside (the parser drops them)
    assert [(e.tag, e.attrib) for e in ET.fromstring(first).iter()] == [(e.tag, e.attrib) for e in elements]


@pytest.mark.parametrize("urdf, message", [
    ("<robot name='r'><link name='a'/><link name='a'/></robot>", "link 'a' is declared twice"),
    ("<robot name='r'><link name='a'/><link name='b'/></robot>", "expected one root link, found 2"),
])
def test_parse_refuses_as_the_whole_does(urdf, message):
    with pytest.raises(DescriptionError, match=message) as staged:
        _parse_urdf_model(urdf, "doc")
    with pytest.raises(DescriptionError) as whole:
        urdf_to_mjcf(urdf, source="doc")
    assert str(staged.value) == str(whole.value)
