"""Rendering the xacro: the hash-keyed cache, atomic writes, the rendered documents, yourdfpy.

The session cache is a temporary folder (tests/conftest.py); tests that count files use their
own empty cache folder through ``monkeypatch.setenv("PSM_MODEL_CACHE", ...)``.
"""

import os
import re
import shutil
import xml.etree.ElementTree as ET

import pytest
import yourdfpy

from dh_reference import dh_tip
from helpers import assert_close
from psm_model import InvalidChoiceError, ParameterSetError, render_urdf, urdf_path
from psm_model.description import urdf_directory
from psm_model._files import write_text_atomically

VARIANTS = [(model, tool) for model in ("full", "simplified") for tool in ("400006", "420006")]
RBE501 = urdf_directory() / "params" / "rbe501.yaml"
MOVING_LINKS = {
    "full": {"yaw_link", "back_bar_link", "front_bar_link", "bottom_bar_link", "top_bar_link", "carrier_link",
             "insertion_link", "roll_link", "wrist_pitch_link", "wrist_yaw_link", "jaw_link"},
    "simplified": {"yaw_link", "pitch_link", "insertion_link", "roll_link", "wrist_pitch_link", "wrist_yaw_link",
                   "jaw_link"},
}
MASSLESS_LINKS = {"rcm_link", "base_link", "tool_cp_link", "tool_tip_link"}


@pytest.fixture
def empty_cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("PSM_MODEL_CACHE", str(folder))
    return folder


def _files(folder):
    return sorted(p.name for p in folder.iterdir()) if folder.exists() else []


# --------------------------------------------------------------------------- the cache
def test_cache_location_follows_the_environment(cache_dir, tmp_path, monkeypatch):
    assert urdf_path("full").parent == cache_dir
    monkeypatch.delenv("PSM_MODEL_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert urdf_path("simplified").parent == tmp_path / "xdg" / "psm-model"


def test_same_inputs_same_file_without_rerendering(empty_cache):
    first = urdf_path("full", tool="400006")
    old = 1_000_000_000  # 2001: any re-render would set a new mtime
    os.utime(first, ns=(old * 10**9, old * 10**9))
    second = urdf_path("full", tool="400006")
    assert second == first
    assert first.stat().st_mtime_ns == old * 10**9, "the cached URDF was written again"
    assert render_urdf("full", tool="400006") == first.read_text()
    assert _files(empty_cache) == [first.name]


def test_every_argument_is_part_of_the_key(empty_cache):
    paths = {urdf_path(model, tool=tool) for model, tool in VARIANTS}
    paths.add(urdf_path("full", tool="400006", prefix="PSM1_"))
    paths.add(urdf_path("full", tool=400006))  # the tool as an int is the same variant
    paths.add(urdf_path("full", tool="400006", arm="si"))
    paths.add(urdf_path("full", tool="420006-geared"))
    assert len(paths) == 7
    assert len(_files(empty_cache)) == 7


def test_editing_the_params_file_changes_the_key(empty_cache, tmp_path):
    params = tmp_path / "mine.yaml"
    shutil.copy(RBE501, params)
    original = urdf_path("simplified", params=params)
    assert original.read_text() == urdf_path("simplified", params="rbe501").read_text()
    params.write_text(params.read_text().replace("mass: 2.0", "mass: 2.5"))
    edited = urdf_path("simplified", params=params)
    assert edited != original
    assert 'value="2.5"' in edited.read_text() and 'value="2.5"' not in original.read_text()
    params.write_text(params.read_text() + "# a comment\n")  # the key hashes the file's bytes
    assert urdf_path("simplified", params=params) not in {original, edited}


def test_a_bad_params_file_leaves_nothing_in_the_cache(empty_cache, tmp_path):
    urdf_path("simplified")
    before = _files(empty_cache)
    params = tmp_path / "bad.yaml"
    params.write_text(RBE501.read_text().replace("mass: 2.0", "mass: -2.0"))
    with pytest.raises(ParameterSetError, match="mass must be positive"):
        urdf_path("simplified", params=params)
    assert _files(empty_cache) == before


def test_write_text_atomically_leaves_no_partial_file(tmp_path):
    target = tmp_path / "out" / "psm.urdf"
    target.parent.mkdir()  # write_text_atomically creates no folders
    write_text_atomically(target, "first")
    assert target.read_text() == "first"
    with pytest.raises(TypeError):
        write_text_atomically(target, 12345)  # the write itself fails
    assert target.read_text() == "first", "the old file was damaged"
    assert _files(target.parent) == ["psm.urdf"], "a temporary file was left behind"
    write_text_atomically(target, "second")
    assert target.read_text() == "second"
    assert _files(target.parent) == ["psm.urdf"]


def test_write_text_atomically_keeps_ordinary_permissions(tmp_path):
    """A new file gets 0o666 less the umask (not mkstemp's 0o600); a replaced file keeps its mode."""
    umask = os.umask(0o022)
    try:
        fresh = tmp_path / "fresh.urdf"
        write_text_atomically(fresh, "x")
        assert oct(fresh.stat().st_mode & 0o777) == oct(0o644)
        kept = tmp_path / "kept.urdf"
        kept.write_text("old")
        kept.chmod(0o640)
        write_text_atomically(kept, "new")
        assert oct(kept.stat().st_mode & 0o777) == oct(0o640) and kept.read_text() == "new"
    finally:
        os.umask(umask)


def test_invalid_variants_are_refused(empty_cache):
    for kwargs, match in (({"model": "half"}, "full, simplified"), ({"tool": "400008"}, "400006, 400007, .*420093"),
                          ({"arm": "xi"}, "classic, si"),
                          ({"prefix": "PSM 1"}, "prefix"), ({"prefix": "<x>"}, "prefix"),
                          ({"params": "no_such_set"}, "rbe501")):
        with pytest.raises(InvalidChoiceError, match=match):
            urdf_path(**kwargs)
    assert _files(empty_cache) == []


# --------------------------------------------------------------------------- the documents
@pytest.mark.parametrize("model, tool", VARIANTS)
def test_rendered_document(model, tool):
    text = render_urdf(model, tool=tool)
    root = ET.fromstring(text)
    assert root.tag == "robot"
    assert not re.search(r"1\.570[78]\b", text), "a rounded pi/2 in the URDF"
    links = {link.get("name"): link for link in root.iter("link")}
    assert set(links) == MOVING_LINKS[model] | MASSLESS_LINKS
    for name in MOVING_LINKS[model]:
        assert links[name].find("inertial") is not None, f"{name} has no <inertial>"
        assert links[name].find("visual") is not None, f"{name} has no <visual>"
    for name in MASSLESS_LINKS:
        assert links[name].find("inertial") is None
    joints = list(root.iter("joint"))
    assert not [j.get("name") for j in joints if j.get("type") == "continuous"]
    mimics = [j for j in joints if j.find("mimic") is not None]
    assert len(mimics) == (4 if model == "full" else 0)
    for joint in mimics:
        assert joint.get("type") == "revolute" and joint.find("limit") is not None
    assert root.find(".//mesh") is None  # primitive visuals only
    colours = {m.get("name") for m in root.iter("material") if m.find("color") is not None}
    assert len(colours) >= len(MOVING_LINKS["simplified"])


def test_prefix_reaches_every_name():
    root = ET.fromstring(render_urdf("full", prefix="PSM2_"))
    names = [e.get("name") for e in root.iter() if e.tag in ("link", "joint")]
    names += [e.get("link") for e in root.iter() if e.tag in ("parent", "child")]
    names += [e.get("joint") for e in root.iter("mimic")]
    assert names and all(name.startswith("PSM2_") for name in names), [n for n in names if not n.startswith("PSM2_")]


@pytest.mark.parametrize("model, tool", VARIANTS)
def test_yourdfpy_loads_every_variant_and_agrees_with_dh(model, tool, rng):
    robot = yourdfpy.URDF.load(str(urdf_path(model, tool=tool)), load_meshes=False, build_collision_scene_graph=False)
    assert robot.actuated_joint_names == ["yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw"]
    assert len(robot.link_map) == len(MOVING_LINKS[model] | MASSLESS_LINKS)
    assert len(robot.joint_map) == len(robot.link_map) - 1
    lower = [robot.joint_map[name].limit.lower for name in robot.actuated_joint_names]
    upper = [robot.joint_map[name].limit.upper for name in robot.actuated_joint_names]
    for q in rng.uniform(lower, upper, size=(20, 7)):
        robot.update_cfg(q)
        assert_close(robot.get_transform("tool_tip_link", "rcm_link"), dh_tip(q, tool), atol=1e-9,
                     what=f"yourdfpy {model}/{tool} tip vs DH")


def test_the_xacro_works_standalone():
    """ROS users run xacro on the file directly: defaults give the same URDF as render_urdf, and
    bad arguments stop with a message naming the valid choices."""
    import xacro

    source = str(urdf_directory() / "psm.urdf.xacro")
    # the xacro's own default set is the report's (rbe501)
    assert xacro.process_file(source).toprettyxml(indent="  ") == render_urdf("full", tool="400006", params="rbe501")
    standalone = xacro.process_file(source, mappings={"model": "simplified", "tool": "420006", "prefix": "PSM2_"})
    assert standalone.toprettyxml(indent="  ") == render_urdf("simplified", tool="420006", prefix="PSM2_", params="rbe501")
    si_snake = xacro.process_file(source, mappings={"tool": "400143", "arm": "si"})  # the whole catalogue
    assert si_snake.toprettyxml(indent="  ") == render_urdf("full", tool="400143", arm="si", params="rbe501")  # an extract
    for mappings, match in (({"model": "half"}, "valid_choices_are_full_simplified"),
                            ({"tool": "1"}, "unknown tool argument '1'; valid choices: 400001, .*, 420327"),
                            ({"arm": "xi"}, "unknown arm argument 'xi'; valid choices: classic, si")):
        with pytest.raises(xacro.XacroException, match=match):
            xacro.process_file(source, mappings=mappings)


def test_editing_the_instrument_catalogue_changes_the_key(empty_cache, tmp_path, monkeypatch):
    """The catalogue is an input of every variant: a changed byte renders anew, and the
    rendered URDF follows an edited number."""
    from psm_model.description import instruments, render

    folder = tmp_path / "urdf"
    shutil.copytree(urdf_directory(), folder)
    monkeypatch.setattr(render, "urdf_directory", lambda: folder)
    monkeypatch.setattr(instruments, "urdf_directory", lambda: folder)
    original = urdf_path("simplified", tool="400006")
    catalogue = folder / "instruments.yaml"
    catalogue.write_text(catalogue.read_text() + "# a comment\n")
    commented = urdf_path("simplified", tool="400006")
    assert commented != original and commented.read_text() == original.read_text()
    text = catalogue.read_text()
    start = text.index('  "400006":')
    catalogue.write_text(text[:start] + text[start:].replace("d: 0.4162", "d: 0.4163", 1))
    edited = urdf_path("simplified", tool="400006")
    assert edited not in {original, commented}
    assert 'xyz="0.0 0.0 0.4163"' in edited.read_text() and 'xyz="0.0 0.0 0.4163"' not in original.read_text()
