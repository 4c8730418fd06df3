"""psm-mjcf --scene DIR: a Menagerie-style folder whose scene.xml renders headless (EGL) to a
framed, lit picture of the arm. Rendering runs in a subprocess (MUJOCO_GL is read at import);
it skips when EGL is unavailable, unless CI is set."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap

import pytest

pytest.importorskip("mujoco")

from psm_model.cli.mjcf import main as psm_mjcf  # noqa: E402

RENDER = textwrap.dedent("""
    import json, sys
    import mujoco
    import numpy as np
    model = mujoco.MjModel.from_xml_path(sys.argv[1])
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    renderer = mujoco.Renderer(model, 480, 640)
    renderer.update_scene(data, camera="overview")
    rgb = renderer.render().astype(float)
    renderer.enable_segmentation_rendering()
    renderer.update_scene(data, camera="overview")
    ids = renderer.render()[..., 0]
    floor = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "scene_floor")
    arm = (ids >= 0) & (ids != floor)
    rows, cols = np.nonzero(arm)
    print(json.dumps({"fraction": float(arm.mean()), "rows": [int(rows.min()), int(rows.max())],
                      "cols": [int(cols.min()), int(cols.max())], "arm_brightness": float(rgb[arm].mean()),
                      "floor_pixels": float((ids == floor).mean())}))
""")


def _render(scene):
    env = {**os.environ, "MUJOCO_GL": "egl"}
    done = subprocess.run([sys.executable, "-c", RENDER, str(scene)], capture_output=True, text=True, env=env,
                          timeout=120)
    if done.returncode != 0:
        if os.environ.get("CI"):
            pytest.fail(f"headless rendering failed under CI: {done.stderr.strip()[-400:]}")
        pytest.skip(f"headless MuJoCo rendering (EGL) unavailable: {done.stderr.strip()[-200:]}")
    return json.loads(done.stdout)


@pytest.mark.parametrize("argv", [[], ["--arm", "si", "--mounting-pitch", "-0.7854"]])
def test_scene_renders_a_framed_lit_arm(argv, tmp_path, capsys):
    folder = tmp_path / "psm_scene"
    assert psm_mjcf(["--scene", str(folder), *argv]) == 0
    capsys.readouterr()
    assert sorted(p.name for p in folder.iterdir()) == ["README.md", "psm.xml", "scene.xml"]
    scene = (folder / "scene.xml").read_text()
    assert '<include file="psm.xml"/>' in scene and 'offwidth="1280"' in scene and 'name="overview"' in scene
    picture = _render(folder / "scene.xml")
    assert 0.03 < picture["fraction"] < 0.6, picture            # the arm fills a good part of the frame
    assert picture["rows"][0] > 0 and picture["cols"][0] > 0 and picture["cols"][1] < 639, picture  # framed
    assert picture["arm_brightness"] > 40, picture               # lit (0-255)
    assert picture["floor_pixels"] > 0.1, picture                # the floor is in view


def test_scene_with_meshes_carries_their_licence(tmp_path, capsys):
    from tests.saw.support import CANDIDATES

    meshes = next((c / "dvrk_model_meshes" for c in CANDIDATES if (c / "dvrk_model_meshes").is_dir()), None)
    if meshes is None:
        pytest.skip("dvrk_model meshes not available under ../shared/reference")
    folder = tmp_path / "scene"
    assert psm_mjcf(["--scene", str(folder), "--meshes", str(meshes)]) == 0
    capsys.readouterr()
    assert (folder / "LICENSE-meshes").read_bytes() == (meshes / "LICENSE").read_bytes()
    assert "LICENSE-meshes" in (folder / "README.md").read_text()
    assert psm_mjcf(["--scene", str(folder)]) == 0  # again without meshes: the licence left is named
    err = capsys.readouterr().err
    assert "warning:" in err and "also holds LICENSE-meshes, not written by this run" in err, err


@pytest.mark.parametrize("argv, fragment", [
    (["-o", "x.xml"], "leave -o out"),
    (["--scene", "missing/deeper"], "its parent folder does not exist"),
    (["--scene", "file.txt"], "exists and is not a folder"),
    (["--scene", ""], "an empty path"),
    (["--scene", "-"], "a scene is a folder"),
])
def test_bad_scene_arguments(argv, fragment, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(SystemExit) as exit_:
        psm_mjcf(["--scene", "ok", *argv] if argv[0] == "-o" else argv)
    err = capsys.readouterr().err
    assert exit_.value.code == 2 and fragment in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "ok").exists() and not (tmp_path / "x.xml").exists()
