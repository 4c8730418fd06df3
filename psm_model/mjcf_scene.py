"""A MuJoCo Menagerie-style folder for the PSM: ``psm.xml``, ``scene.xml``, a README.

``scene.xml`` includes ``psm.xml`` and adds what a picture needs: a skybox, a checkered floor
perpendicular to gravity below everything the arm reaches, a directional light along gravity
and a headlight, a camera (``overview``) that frames the arm, and the offscreen buffer size
(:data:`OFFSCREEN`) for headless rendering. The arm's extent is measured with MuJoCo itself
(geom bounding spheres at the home keyframe and at seeded configurations within the joint
limits), in rcm_link [m].
"""

from __future__ import annotations

import logging
import math
import os
from pathlib import Path

import numpy as np

from psm_model.mjcf import format_number

logger = logging.getLogger(__name__)

#: The offscreen framebuffer written into ``<visual><global>`` [pixels]: width, height.
OFFSCREEN = (1280, 960)
#: The camera's vertical field of view [deg] (MuJoCo's default).
FOVY = 45.0
#: Camera azimuth and elevation about the arm, in the gravity-levelled frame [deg].
VIEW = (-35.0, 15.0)
#: Seeded configurations the floor is placed below.
POSES = 16


def _numbers(values) -> str:
    return " ".join(format_number(float(v)) for v in values)


def arm_extent(psm_xml: str, poses: int = POSES) -> tuple[np.ndarray, float, np.ndarray]:
    """The centre [m] and radius [m] of the arm at its home keyframe, and every geom's bounding
    sphere extreme points over seeded configurations, (K, 3), all in rcm_link."""
    import mujoco

    model = mujoco.MjModel.from_xml_string(psm_xml)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    solid = model.geom_rbound > 0
    centres, radii = data.geom_xpos[solid].copy(), model.geom_rbound[solid]
    low, high = (centres - radii[:, None]).min(axis=0), (centres + radii[:, None]).max(axis=0)
    centre = 0.5 * (low + high)
    radius = float(np.max(np.linalg.norm(centres - centre, axis=1) + radii))
    rng = np.random.default_rng(0)
    lower, upper = model.jnt_range[:, 0], model.jnt_range[:, 1]
    points = [centres + radii[:, None] * s for s in (-1, 1)]
    for _ in range(poses):
        data.qpos[:] = np.where(model.jnt_limited.astype(bool), lower + rng.random(model.nq) * (upper - lower), 0.0)
        mujoco.mj_forward(model, data)
        for s in (-1, 1):
            points.append(data.geom_xpos[solid] + s * radii[:, None])
    return centre, radius, np.concatenate(points)


def _camera(centre: np.ndarray, radius: float, up: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A camera position and its x and y axes, looking at ``centre`` from far enough to frame a
    sphere of ``radius`` in the vertical field of view :data:`FOVY`."""
    h1 = np.array([1.0, 0.0, 0.0]) - up * up[0]
    if np.linalg.norm(h1) < 1e-6:
        h1 = np.array([0.0, 1.0, 0.0]) - up * up[1]
    h1 /= np.linalg.norm(h1)
    h2 = np.cross(up, h1)
    azimuth, elevation = (math.radians(a) for a in VIEW)
    direction = math.cos(elevation) * (math.cos(azimuth) * h1 + math.sin(azimuth) * h2) + math.sin(elevation) * up
    distance = 0.95 * radius / math.tan(math.radians(FOVY) / 2)
    z = direction / np.linalg.norm(direction)
    x = np.cross(up, z)
    x /= np.linalg.norm(x)
    return centre + distance * z, x, np.cross(z, x)


def scene_xml(psm_xml: str, gravity) -> str:
    """``scene.xml`` for ``psm.xml`` (its text) under ``gravity`` [m/s^2, rcm_link]."""
    g = np.asarray(gravity, dtype=float)
    up = 0.0 - g / np.linalg.norm(g) if np.linalg.norm(g) > 0 else np.array([0.0, 0.0, 1.0])
    centre, radius, points = arm_extent(psm_xml)
    floor = centre + up * (float(np.min((points - centre) @ up)) - 0.02)
    camera, x_axis, y_axis = _camera(centre, radius, up)
    width, height = OFFSCREEN
    return f"""<mujoco model="psm scene">
  <include file="psm.xml"/>
  <statistic center="{_numbers(centre)}" extent="{format_number(2 * radius)}"/>
  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global offwidth="{width}" offheight="{height}"/>
  </visual>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="scene_groundplane" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="scene_groundplane" texture="scene_groundplane" texuniform="true" texrepeat="5 5"
              reflectance="0.2"/>
  </asset>
  <worldbody>
    <light name="scene_light" pos="{_numbers(centre + 2.0 * up)}" dir="{_numbers(-up)}" directional="true"/>
    <geom name="scene_floor" type="plane" size="0 0 0.05" pos="{_numbers(floor)}" zaxis="{_numbers(up)}"
          material="scene_groundplane"/>
    <camera name="overview" pos="{_numbers(camera)}" xyaxes="{_numbers(x_axis)} {_numbers(y_axis)}"
            fovy="{format_number(FOVY)}"/>
  </worldbody>
</mujoco>
"""


def mesh_licence(folder: Path | None) -> bytes | None:
    """The licence file of a dvrk_model meshes folder (in it, or in the checkout above it)."""
    if folder is None:
        return None
    for candidate in (folder / "LICENSE", folder.parent / "LICENSE"):
        if candidate.is_file():
            return candidate.read_bytes()[:1_000_000]
    return None


def readme_text(description: str, meshes: str | None, licence: bool) -> str:
    """The folder's README.md."""
    mesh_lines = (f"- The visuals are the dVRK's meshes from {meshes} (jhu-dvrk/dvrk_model), embedded in psm.xml; "
                  + ("their licence is `LICENSE-meshes`." if licence else "no licence file was found beside them: "
                     "see dvrk_model's.") if meshes else "- The visuals are primitive shapes sized from the arm's "
                  "dimensions (no meshes).")
    return f"""# PSM (da Vinci Research Kit Patient Side Manipulator) for MuJoCo

Written by psm-model's `psm-mjcf --scene`: {description}.

- `psm.xml`: the arm (MJCF written from psm-model's URDF; the parallelogram as joint equalities,
  one motor per actuated joint, a `home` keyframe).
- `scene.xml`: includes `psm.xml` and adds a floor perpendicular to gravity, lights, a skybox,
  the `overview` camera framing the arm and a {OFFSCREEN[0]} x {OFFSCREEN[1]} offscreen buffer.
{mesh_lines}
- psm-model is MIT-licensed.

View it with `python -m mujoco.viewer --mjcf scene.xml`, or render headless with
`MUJOCO_GL=egl` and `mujoco.Renderer` from the `overview` camera.
"""


def scene_files(psm_xml: str, gravity, description: str, meshes_folder: str | os.PathLike | None = None
                ) -> dict[str, bytes]:
    """The folder's files by name: ``psm.xml``, ``scene.xml``, ``README.md`` and, with meshes
    that have one, ``LICENSE-meshes``."""
    folder = None if meshes_folder is None else Path(meshes_folder)
    licence = mesh_licence(folder)
    files = {"psm.xml": psm_xml.encode("utf-8"), "scene.xml": scene_xml(psm_xml, gravity).encode("utf-8"),
             "README.md": readme_text(description, None if folder is None else str(folder),
                                      licence is not None).encode("utf-8")}
    if licence is not None:
        files["LICENSE-meshes"] = licence
    return files
