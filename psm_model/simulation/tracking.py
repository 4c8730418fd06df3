"""Tracking a joint reference in simulation, on the model's own plant or on MuJoCo's."""

from __future__ import annotations

from psm_model.actuation import ActuationModel
from psm_model.backends.base import RobotModel
from psm_model.derivatives import JointReference
from psm_model.errors import InvalidChoiceError, InvalidValueError
from psm_model.simulation.common import (CONTROLLERS, DEFAULT_KD, DEFAULT_KP, DEFAULT_MAX_STEP, ENGINES, FROM_SET,
                                         SimulationResult, model_actuation)
from psm_model.simulation.rk4 import simulate_tracking_rk4


def simulate_tracking(model: RobotModel, reference: JointReference, max_step: float = DEFAULT_MAX_STEP,
                      kp=DEFAULT_KP, kd=DEFAULT_KD, controllers=CONTROLLERS,
                      progress=None, controller_model: RobotModel | None = None,
                      engine: str = "model", actuation: ActuationModel | None | str = FROM_SET,
                      controller_actuation: ActuationModel | None | str = FROM_SET) -> dict[str, SimulationResult]:
    """Simulate the reference under feedforward and computed-torque control.

    Args:
        model: the plant (its forward dynamics and gravity are used).
        reference: the joint reference.
        max_step: the largest Runge-Kutta step [s]; with an actuation model whose friction is
            faster, less (:data:`STIFF_STEP_FACTOR`; the results' ``max_step`` says what was used).
        kp: position gain(s) [1/s^2], one or nv values.
        kd: velocity gain(s) [1/s], one or nv values.
        controllers: which of :data:`CONTROLLERS` to run.
        progress: called now and then as ``progress(controller, fraction)``, or None.
        controller_model: the model the controller believes in, which computes the
            feedforward efforts ``rnea(q_r, v_r, a_r)`` (default: the plant itself; another
            model, e.g. with another gravity or parameter set, measures robustness to model
            error).
        engine: ``"model"`` (Runge-Kutta 4 of ``model``'s forward dynamics) or ``"mujoco"``
            (:func:`psm_model.simulation.mujoco_plant.simulate_tracking`: MuJoCo steps the MJCF of
            ``model``, joint limits active, efforts held over each step; needs ``mujoco``).
        actuation: the plant's actuation model (:class:`psm_model.actuation.ActuationModel`),
            None for the rigid plant, or :data:`FROM_SET` (default): the actuation of
            ``model``'s parameter set (:func:`model_actuation`; None when it has none). The
            mujoco engine ignores it: its plant has what the MJCF says (docs/mujoco.md).
        controller_actuation: the actuation efforts the feedforward adds, None for none, or
            :data:`FROM_SET` (default): the plant's ``actuation``.
    Returns:
        controller name -> :class:`SimulationResult`.
    """
    if engine not in ENGINES:
        raise InvalidChoiceError("simulation engine", engine, ENGINES)
    if engine == "model":
        return simulate_tracking_rk4(model, reference, max_step=max_step, kp=kp, kd=kd, controllers=controllers,
                                     progress=progress, controller_model=controller_model, actuation=actuation,
                                     controller_actuation=controller_actuation)
    from psm_model.backends.registry import mujoco_available

    if not mujoco_available():
        raise InvalidValueError("the mujoco engine needs the mujoco package: pip install 'psm-model[mujoco]'")
    from psm_model.simulation.mujoco_plant import simulate_tracking as simulate_on_mujoco

    plant_actuation = model_actuation(model) if isinstance(actuation, str) else actuation
    return simulate_on_mujoco(model, reference, max_step=max_step, kp=kp, kd=kd, controllers=controllers,
                              progress=progress, controller_model=controller_model,
                              controller_actuation=plant_actuation if isinstance(controller_actuation, str)
                              else controller_actuation)
