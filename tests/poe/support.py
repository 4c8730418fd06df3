"""Shared pieces of the psm_model.poe tests: Pinocchio references, robots, tolerances.

Pinocchio is the independent reference: it parses the URDF with its own parser (urdfdom) and
runs its own algorithms. For the PSM, ``psm_model.load_model`` (mimic=True, crba with
``pin.Convention.WORLD``) is used; for the example-robot-data robots, Pinocchio directly, with
the same workarounds (WORLD-convention crba, forward dynamics by solving with it).
"""

from __future__ import annotations

from functools import lru_cache
from importlib import metadata
from pathlib import Path

import numpy as np
import pinocchio as pin

from helpers import assert_close
from psm_model.poe import PoeModel

#: Relative tolerance of every comparison with Pinocchio (scaled by the reference's magnitude).
PINOCCHIO_TOLERANCE = 1e-9

#: The PSM variants: (model, tool).
PSM_VARIANTS = [(m, t) for m in ("full", "simplified") for t in ("400006", "420006")]

#: example-robot-data robots: a serial arm, one with a prismatic mimic gripper, a tree, a tree
#: with prismatic and mimic joints.
ROBOTS = {
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "allegro_hand": "allegro_hand_description/urdf/allegro_right_hand.urdf",
    "baxter": "baxter_description/urdf/baxter.urdf",
}


def assert_scaled(actual, expected, what: str, tolerance: float = PINOCCHIO_TOLERANCE):
    """``|actual - expected| <= tolerance * max(1, max |expected|)`` element-wise."""
    expected = np.asarray(expected, dtype=float)
    scale = max(1.0, float(np.max(np.abs(expected)))) if expected.size else 1.0
    assert_close(actual, expected, atol=tolerance * scale, what=what)


def robots_directory() -> Path:
    """The robots folder of the example-robot-data package (a data-only cmeel wheel)."""
    return Path(metadata.distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots"))


@lru_cache(maxsize=None)
def poe_psm(model: str, tool: str) -> PoeModel:
    """A cached PoeModel of a PSM variant (do not mutate)."""
    return PoeModel.from_variant(model=model, tool=tool)


class PinocchioRobot:
    """A URDF in Pinocchio (mimic=True), with q permuted into a PoeModel's joint order."""

    def __init__(self, path: Path, joint_names: tuple[str, ...]):
        self.model = pin.buildModelFromUrdf(str(path), mimic=True)
        self.data = self.model.createData()
        self.index = np.array([self.model.joints[self.model.getJointId(n)].idx_q for n in joint_names])

    def _expand(self, x):
        out = np.zeros(self.model.nq)
        out[self.index] = x
        return out

    def frame_placement(self, q, frame: str) -> np.ndarray:
        pin.framesForwardKinematics(self.model, self.data, self._expand(q))
        return self.data.oMf[self.model.getFrameId(frame, pin.FrameType.BODY)].homogeneous.copy()

    def frame_jacobian(self, q, frame: str, reference) -> np.ndarray:
        fid = self.model.getFrameId(frame, pin.FrameType.BODY)
        return pin.computeFrameJacobian(self.model, self.data, self._expand(q), fid, reference)[:, self.index]

    def rnea(self, q, v, a) -> np.ndarray:
        return pin.rnea(self.model, self.data, self._expand(q), self._expand(v), self._expand(a))[self.index]

    def mass_matrix(self, q) -> np.ndarray:
        M = pin.crba(self.model, self.data, self._expand(q), pin.Convention.WORLD)
        M = np.triu(M) + np.triu(M, 1).T
        return M[np.ix_(self.index, self.index)]

    def gravity_torque(self, q) -> np.ndarray:
        return pin.computeGeneralizedGravity(self.model, self.data, self._expand(q))[self.index]

    def nonlinear_effects(self, q, v) -> np.ndarray:
        return pin.nonLinearEffects(self.model, self.data, self._expand(q), self._expand(v))[self.index]

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        return np.linalg.solve(self.mass_matrix(q), tau - self.nonlinear_effects(q, v))

    @property
    def body_frames(self) -> list[str]:
        return [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]


@lru_cache(maxsize=None)
def robot_pair(name: str) -> tuple[PoeModel, PinocchioRobot]:
    """(PoeModel, PinocchioRobot) of an example-robot-data robot, cached (do not mutate)."""
    path = robots_directory() / ROBOTS[name]
    poe = PoeModel.from_urdf(path)
    return poe, PinocchioRobot(path, poe.joint_names)


def random_state(model, rng: np.random.Generator, count: int):
    """q within the limits, v and a standard normal: three (count, nq) arrays."""
    q = model.random_configuration(rng, count)
    v = rng.normal(size=q.shape)
    a = rng.normal(size=q.shape)
    return q, v, a
