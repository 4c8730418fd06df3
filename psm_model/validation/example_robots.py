"""An independent reference beyond the PSM: example-robot-data robots in Pinocchio.

The hand-written :mod:`psm_model.backends.poe` backend is checked on other robots too: a serial arm
(ur5), one with a prismatic mimic finger (panda), a tree (allegro hand) and a tree with
prismatic and mimic joints (baxter). :class:`PinocchioRobot` runs Pinocchio directly on the
URDF (its own urdfdom parse, ``mimic=True``), with the workarounds ``PsmModel`` uses
(WORLD-convention crba, forward dynamics by solving with M and h), and permutes q into the
PoeModel's joint order. Units SI; poses 4 x 4 in the URDF's root frame; Jacobians 6 x nv with
linear rows first (Pinocchio's layout).

The URDFs come from the ``example-robot-data`` package (a data-only wheel, a dependency).
"""

from __future__ import annotations

from functools import lru_cache
from importlib import metadata
from pathlib import Path

import numpy as np
import pinocchio as pin

#: Robot name -> URDF path under example-robot-data's ``robots`` folder.
ROBOTS = {
    "ur5": "ur_description/urdf/ur5_robot.urdf",
    "panda": "panda_description/urdf/panda.urdf",
    "allegro_hand": "allegro_hand_description/urdf/allegro_right_hand.urdf",
    "baxter": "baxter_description/urdf/baxter.urdf",
}


def robots_directory() -> Path:
    """The robots folder of the example-robot-data package (a data-only cmeel wheel)."""
    return Path(str(metadata.distribution("example-robot-data").locate_file(
        "cmeel.prefix/share/example-robot-data/robots")))


class PinocchioRobot:
    """A URDF in Pinocchio (mimic=True), with q permuted into a given joint order.

    Args:
        path: the URDF.
        joint_names: the actuated joints in the order of the q, v, a passed to the methods.
    """

    def __init__(self, path: Path, joint_names: tuple[str, ...]):
        self.model = pin.buildModelFromUrdf(str(path), mimic=True)
        self.data = self.model.createData()
        self.index = np.array([self.model.joints[self.model.getJointId(n)].idx_q for n in joint_names])

    def _expand(self, x):
        out = np.zeros(self.model.nq)
        out[self.index] = x
        return out

    def frame_placement(self, q, frame: str) -> np.ndarray:
        """Pose of a body frame in the root frame (4 x 4, metres)."""
        pin.framesForwardKinematics(self.model, self.data, self._expand(q))
        return self.data.oMf[self.model.getFrameId(frame, pin.FrameType.BODY)].homogeneous.copy()

    def frame_jacobian(self, q, frame: str, reference) -> np.ndarray:
        """Frame Jacobian (6 x nv, linear rows first); reference a ``pin.ReferenceFrame``."""
        fid = self.model.getFrameId(frame, pin.FrameType.BODY)
        return pin.computeFrameJacobian(self.model, self.data, self._expand(q), fid, reference)[:, self.index]

    def rnea(self, q, v, a) -> np.ndarray:
        """Inverse dynamics [N m, N]."""
        return pin.rnea(self.model, self.data, self._expand(q), self._expand(v), self._expand(a))[self.index]

    def mass_matrix(self, q) -> np.ndarray:
        """Joint-space mass matrix (crba, WORLD convention, symmetrised)."""
        M = pin.crba(self.model, self.data, self._expand(q), pin.Convention.WORLD)
        M = np.triu(M) + np.triu(M, 1).T
        return M[np.ix_(self.index, self.index)]

    def gravity_torque(self, q) -> np.ndarray:
        """Gravity efforts g(q) [N m, N]."""
        return pin.computeGeneralizedGravity(self.model, self.data, self._expand(q))[self.index]

    def nonlinear_effects(self, q, v) -> np.ndarray:
        """Bias efforts h(q, v) = C v + g [N m, N]."""
        return pin.nonLinearEffects(self.model, self.data, self._expand(q), self._expand(v))[self.index]

    def forward_dynamics(self, q, v, tau) -> np.ndarray:
        """Joint accelerations solving ``M a = tau - h``."""
        return np.linalg.solve(self.mass_matrix(q), tau - self.nonlinear_effects(q, v))

    @property
    def body_frames(self) -> list[str]:
        """Names of the body frames (one per URDF link)."""
        return [f.name for f in self.model.frames if f.type == pin.FrameType.BODY]


@lru_cache(maxsize=None)
def robot_pair(name: str):
    """(PoeModel, PinocchioRobot) of an example-robot-data robot, cached (do not mutate).

    Args:
        name: a key of :data:`ROBOTS`.
    """
    from psm_model.backends.poe import PoeModel

    path = robots_directory() / ROBOTS[name]
    poe = PoeModel.from_urdf(path)
    return poe, PinocchioRobot(path, poe.joint_names)
