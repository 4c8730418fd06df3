"""The MuJoCo plant with the whole actuation model, applied as joint forces each step.

The MJCF's joint attributes hold only part of an actuation model
(:func:`psm_model.mjcf.joint_actuation`: no offsets, Dahl states, counterbalance or
motor-side Coulomb, friction as a hard constraint). Here the plant's MJCF carries only the
**diagonal** of the joint-space rotor inertia ``J_rotor = S^T diag(armature) S`` (as
``armature``: MuJoCo integrates it implicitly) and every other term of
:class:`psm_model.actuation.ChannelForm` goes into ``qfrc_applied``, held over each step::

    f = -(tau_act(q, v, z) + (J_rotor - diag(J_rotor)) a_previous)

with the Dahl states z stepped exactly (:func:`psm_model.actuation.dahl_state`'s update) and
``a_previous`` the last step's acceleration (the wrist motors' off-diagonal rotor inertia,
explicit). The arm then has the friction, offsets, springs, counterbalance and motor-side
wrist terms of :class:`psm_model.simulation.ActuatedPlant`, with MuJoCo's joint limits.
"""

from __future__ import annotations

import logging

import numpy as np

from psm_model.actuation import COUNTERBALANCE_JOINT, ActuationModel, channel_form
from psm_model.backends.mujoco import MujocoModel

logger = logging.getLogger(__name__)


class ActuationForce:
    """The joint forces of an actuation model for :func:`psm_model.simulation.mujoco_plant.run` (``applied``).

    Args:
        model: a RobotModel for the counterbalance's axis (its kinematics and gravity).
        actuation: the plant's actuation model, over the model's joints.
    """

    def __init__(self, model, actuation: ActuationModel):
        self.model = model
        self.form = channel_form(actuation)
        inertia = self.form.inertia
        self.off_diagonal = inertia - np.diag(np.diag(inertia))
        self._gravity = np.asarray(model.gravity, dtype=float)
        self._axis = f"{COUNTERBALANCE_JOINT}_link" if self.form.counterbalance != 0.0 else None
        self.z: np.ndarray | None = None
        self._v: np.ndarray | None = None
        self._dt = 0.0

    def force(self, q, v, dt: float) -> np.ndarray:
        """The force (nq,) [N m; N] to hold over the next step from state (q, v)."""
        q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
        if self.z is None:
            self.z = self.form.initial_dahl(v)
            accel = np.zeros_like(v)
        else:
            w = self.form.selection @ v
            sign = np.sign(w)
            self.z = sign + (self.z - sign) * np.exp(-self.form.dahl_shape * np.abs(w) * self._dt)
            accel = (v - self._v) / self._dt
        self._v, self._dt = v.copy(), float(dt)
        along = 0.0
        if self._axis is not None:
            along = float(self.model.forward_kinematics(q, frame=self._axis)[:3, 2] @ self._gravity)
        return -(self.form.effort(q, v, self.z if self.form.has_dahl else None, along) + self.off_diagonal @ accel)


def actuated_plant(model, actuation: ActuationModel) -> MujocoModel:
    """The MuJoCo plant of a packaged PSM model whose MJCF has only the rotor inertia's diagonal.

    Args:
        model: a RobotModel with a ``variant`` (``psm_model.load_model(...)``).
        actuation: its actuation model.
    """
    from psm_model.description.render import variant_urdf
    from psm_model.mjcf import urdf_to_mjcf

    variant = model.variant
    prefix = variant.prefix
    path, _ = variant_urdf(variant)
    diagonal = np.diag(channel_form(actuation).inertia)
    fields = {prefix + name: {"armature": float(diagonal[j]), "damping": 0.0, "frictionloss": 0.0, "stiffness": 0.0}
              for j, name in enumerate(actuation.joint_names)}
    xml = urdf_to_mjcf(path.read_text(), source=f"psm {variant.model} {variant.tool} (whole actuation)",
                       gravity=np.asarray(model.gravity, dtype=float), actuation=fields,
                       actuation_notes=["Actuation: the rotor inertia's diagonal only; psm_model.simulation.mujoco_actuated",
                                        "applies every other term as joint forces each step."])
    plant = MujocoModel(xml, source="psm (MJCF, whole actuation)", prefix=prefix)
    if plant.joint_names != tuple(model.joint_names):
        plant = MujocoModel(xml, source=plant.source, prefix=prefix, joint_names=model.joint_names,
                            gravity=model.gravity)
    return plant
