"""MuJoCo as the simulation plant: feedforward and computed-torque tracking on the MJCF model.

The plant is the MuJoCo model of the MJCF (every joint of the tree, the parallelogram closed by
its joint equalities, **joint limits active**, armature, damping and friction loss as the MJCF
has them), stepped by ``mj_step`` with the MJCF's integrator (``implicitfast``). The controller
uses the psm-model RobotModel it is given (Pinocchio, PoE or MuJoCo's reduced model): its
``rnea`` for the feedforward efforts and its ``mass_matrix`` for the computed-torque correction.

Time grid and efforts: the step points are those of :func:`psm_model.simulation.step_grid` (each
sample interval split into equal steps no longer than ``max_step``; MuJoCo's timestep is set to
each step's length). The effort is computed at the start t_k of each step and **held** over the
step (zero-order hold, as MuJoCo applies ``ctrl``):

- ``feedforward``: ``tau_k = rnea(q_r(t_k), v_r(t_k), a_r(t_k))``, open loop; the arm drifts and
  stops at its joint limits;
- ``computed_torque``: ``tau_k = tau_ff,k + M(q_k) (Kp (q_r(t_k) - q_k) + Kd (v_r(t_k) - v_k))``.

Each effort goes to the ``<motor>`` of its joint (found by joint name). Measured at every step
point: joint errors ``q - q_r`` of the actuated joints, the tool tip from MuJoCo's ``tool_tip``
site (or the tip body) against the controller model's FK of the reference, both in the world
(rcm_link) frame, and the parallelogram's closure error ``max |q_mimic - (m q_primary + b)|``
[rad] over the mimic joints.
"""

from __future__ import annotations

import logging
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from psm_model.constants import TIP_FRAME
from psm_model.errors import DescriptionError, DimensionError, InvalidChoiceError
from psm_model.backends.mujoco import MujocoModel
from psm_model.simulation import common as sim

logger = logging.getLogger(__name__)

#: A run whose joint positions [rad, m] or velocities exceed this has diverged.
DIVERGENCE_BOUND = 1e6


def plant_for(model) -> MujocoModel:
    """The MuJoCo plant of a RobotModel: the same robot through the MJCF writer.

    A :class:`MujocoModel` is used as it is; a model of the packaged PSM (one with a
    ``variant``) is written with its parameter set (so its actuation reaches the MJCF); any
    other model is translated from its URDF (``urdf_text``, or the file named by ``source``).
    The plant's joints are the model's, matched by name; its gravity is the model's.

    Raises:
        DescriptionError: no URDF to build the plant from, or a joint the MJCF lacks.
    """
    if isinstance(model, MujocoModel):
        return model
    variant = getattr(model, "variant", None)
    gravity = np.asarray(model.gravity, dtype=float)
    prefix = getattr(model, "prefix", "")
    if variant is not None:
        plant = MujocoModel.from_variant(variant.with_gravity(gravity))
    else:
        text = getattr(model, "urdf_text", None)
        source = str(getattr(model, "source", "<model>"))
        if text is None and Path(source).is_file():
            text = Path(source).read_text()
        if text is None:
            raise DescriptionError(f"{source}: no URDF to build the MuJoCo plant from")
        plant = MujocoModel.from_urdf_text(text, source=source, prefix=prefix, gravity=gravity,
                                           base_directory=Path(source).parent if Path(source).is_file() else None)
    if plant.joint_names != tuple(model.joint_names):
        plant = MujocoModel(plant.xml, source=plant.source, prefix=prefix, joint_names=model.joint_names,
                            gravity=gravity, path=plant.path)
    return plant


def _motor_indices(plant: MujocoModel) -> np.ndarray:
    """The actuator driving each actuated joint, by joint name."""
    m = plant.mj_model
    by_joint = {}
    for u in range(m.nu):
        if int(m.actuator_trntype[u]) == int(mujoco.mjtTrn.mjTRN_JOINT):
            by_joint[int(m.actuator_trnid[u, 0])] = u
    out = []
    for name in plant.joint_names:
        joint = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
        if joint not in by_joint:
            raise DescriptionError(f"{plant.source}: no <motor> drives joint {name!r}")
        u = by_joint[joint]
        if m.actuator_gear[u, 0] != 1.0 or m.actuator_ctrllimited[u] or m.actuator_biastype[u] != 0:
            raise DescriptionError(f"{plant.source}: the actuator of joint {name!r} is not a plain motor of gear 1")
        out.append(u)
    return np.array(out, dtype=int)


def _tip(plant: MujocoModel, tip_frame: str) -> tuple[str, int]:
    m = plant.mj_model
    for kind, obj, name in (("site", mujoco.mjtObj.mjOBJ_SITE, "tool_tip"), ("body", mujoco.mjtObj.mjOBJ_BODY, tip_frame)):
        for candidate in (plant.prefix + name, name):
            index = mujoco.mj_name2id(m, obj, candidate)
            if index >= 0:
                return kind, index
    raise DescriptionError(f"{plant.source}: no tool_tip site and no {tip_frame} body")


@dataclass(frozen=True)
class _Addresses:
    """Where the plant's joints sit in MuJoCo's state (indices into ``qpos``, ``qvel``)."""

    qpos: np.ndarray  # qpos address of each joint of the mimic map's full list
    full_dof: np.ndarray  # dof address of each joint of the full list
    dof: np.ndarray  # dof address of each actuated joint
    actuated_qpos: np.ndarray  # qpos address of each actuated joint
    mimic_rows: np.ndarray  # the mimic joints' indices in the full list


def _addresses(plant: MujocoModel) -> _Addresses:
    """The plant's joint addresses, by joint name."""
    m = plant.mj_model
    mimic_map = plant.mimic_map
    full = mimic_map.full_joint_names
    mimic_rows = np.flatnonzero(~np.isin(np.arange(len(full)), [full.index(n) for n in plant.joint_names]))
    qpos_address = np.array([m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)] for n in full])
    full_dof = m.jnt_dofadr[[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n) for n in full]]
    dof_address = np.array([m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, n)]
                            for n in plant.joint_names])
    actuated_qpos = qpos_address[[full.index(n) for n in plant.joint_names]]
    return _Addresses(qpos_address, full_dof, dof_address, actuated_qpos, mimic_rows)


class _Recorder:
    """The run's outputs at the step points: joint positions and rates (M, nq) [rad, m; rad/s,
    m/s], the tip pose (M, 4, 4) and the loop closure error (M,) [rad]."""

    def __init__(self, count: int, plant: MujocoModel, d, addresses: _Addresses, tip: tuple[str, int]):
        nq = plant.nq
        self.q, self.v = np.empty((count, nq)), np.empty((count, nq))
        self.tip = np.empty((count, 4, 4))
        self.closure = np.zeros(count)
        self.d, self.at, self.mimic_map = d, addresses, plant.mimic_map
        self.tip_kind, self.tip_index = tip

    def record(self, i: int, qpos: np.ndarray, qvel: np.ndarray) -> None:
        """Store the state at times[i] (``qpos``, ``qvel``) and the tip pose MuJoCo computed for it."""
        d, at = self.d, self.at
        self.q[i] = qpos[at.actuated_qpos]
        self.v[i] = qvel[at.dof]
        pose = np.eye(4)
        if self.tip_kind == "site":
            pose[:3, :3], pose[:3, 3] = d.site_xmat[self.tip_index].reshape(3, 3), d.site_xpos[self.tip_index]
        else:
            pose[:3, :3], pose[:3, 3] = d.xmat[self.tip_index].reshape(3, 3), d.xpos[self.tip_index]
        self.tip[i] = pose
        if len(at.mimic_rows):
            expected = self.mimic_map.full_configuration(self.q[i])[at.mimic_rows]
            self.closure[i] = float(np.max(np.abs(qpos[at.qpos[at.mimic_rows]] - expected)))

    def result(self, keep: int, diverged_at: float | None) -> dict:
        """The first ``keep`` step points, as :func:`run` returns them."""
        return {"q": self.q[:keep], "v": self.v[:keep], "tip": self.tip[:keep], "closure": self.closure[:keep],
                "diverged_at": diverged_at}


def _set_initial_state(d, addresses: _Addresses, mimic_map, q0: np.ndarray, v0: np.ndarray) -> None:
    """Every joint of the tree at the reference's first sample (mimic joints through the map)."""
    d.qpos[addresses.qpos] = mimic_map.full_configuration(q0)
    d.qvel[:] = 0.0
    d.qvel[addresses.full_dof] = mimic_map.full_rate(v0)


@dataclass(frozen=True)
class _Control:
    """What :func:`run` holds on the plant over each step (its arguments of the same names)."""

    controller_model: Any
    effort: np.ndarray
    q_ref: np.ndarray
    v_ref: np.ndarray
    kp: Any
    kd: Any
    rotor_inertia: Any
    applied: Any

    def hold(self, d, at: _Addresses, motors, i: int, q: np.ndarray, v: np.ndarray, dt: float) -> None:
        """Set the motors' efforts, and the applied extras, for the step of ``dt`` [s] from step point i at (q, v)."""
        d.ctrl[motors] = _held_effort(self.controller_model, self.effort[i], q, v, self.q_ref[i], self.v_ref[i],
                                      self.kp, self.kd, self.rotor_inertia)
        if self.applied is not None:
            d.qfrc_applied[at.dof] = self.applied.force(q, v, dt)


def _held_effort(controller_model, effort: np.ndarray, q: np.ndarray, v: np.ndarray, q_ref: np.ndarray,
                 v_ref: np.ndarray, kp, kd, rotor_inertia) -> np.ndarray:
    """The effort held over one step [N m, N]: the feedforward, plus ``(M(q) + rotor_inertia)
    (Kp (q_r - q) + Kd (v_r - v))`` with gains (computed torque)."""
    tau = effort
    if kp is not None:
        inertia = controller_model.mass_matrix(q)
        if rotor_inertia is not None:
            inertia = inertia + rotor_inertia
        tau = tau + inertia @ (kp * (q_ref - q) + kd * (v_ref - v))
    return tau


def _diverged(d, t: float) -> bool:
    """Whether the state past the step (at ``t`` [s]) has diverged (|state| beyond
    :data:`DIVERGENCE_BOUND`, NaN, or MuJoCo's bad-acceleration warning); logs why."""
    size = max(np.abs(d.qpos).max(), np.abs(d.qvel).max())
    if not size <= DIVERGENCE_BOUND:  # also NaN
        logger.warning("MuJoCo simulation diverged at t = %.6g s: |state| = %g", t, size)
        return True
    if d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
        logger.warning("MuJoCo simulation diverged at t = %.6g s: bad accelerations", t)
        return True
    return False


def run(plant: MujocoModel, controller_model, times: np.ndarray, q_ref: np.ndarray, v_ref: np.ndarray,
        effort: np.ndarray, kp=None, kd=None, tip_frame: str = TIP_FRAME, progress=None,
        rotor_inertia=None, applied=None) -> dict:
    """Step the MuJoCo plant along the step points under held efforts.

    Args:
        plant: the MuJoCo model (its :attr:`~MujocoModel.mj_model` is stepped; gravity as set).
        controller_model: the RobotModel whose ``mass_matrix`` scales the computed-torque
            correction (unused without gains).
        times: step points [s], (M,).
        q_ref, v_ref: the reference at the step points, (M, nq) each.
        effort: feedforward efforts at the step points, (M, nq) [N m, N].
        kp, kd: gains (nq,) [1/s^2], [1/s] for computed torque, or None for feedforward.
        tip_frame: the tip body used when the MJCF has no ``tool_tip`` site.
        progress: called now and then with the fraction done (0 to 1), or None.
        rotor_inertia: the controller's joint-space rotor inertia (nq, nq) [kg m^2; kg] added to
            its ``mass_matrix`` in the computed-torque correction, or None.
        applied: extra joint efforts of the plant, or None: an object whose ``force(q, v, dt)``
            gives (nq,) [N m; N], put in ``qfrc_applied`` and held over each step
            (:mod:`psm_model.simulation.mujoco_actuated`: the whole actuation model).
    Returns:
        A dict: ``q``, ``v`` (M', nq) at the step points, ``tip`` (M', 4, 4) the plant's tip pose,
        ``closure`` (M',) the loop closure error [rad], ``diverged_at`` (s or None); M' < M only
        when the run diverged.
    """
    m = plant.mj_model
    d = mujoco.MjData(m)
    motors = _motor_indices(plant)
    tip = _tip(plant, tip_frame)
    at = _addresses(plant)
    control = _Control(controller_model, effort, q_ref, v_ref, kp, kd, rotor_inertia, applied)
    count = len(times)
    out = _Recorder(count, plant, d, at, tip)
    _set_initial_state(d, at, plant.mimic_map, q_ref[0], v_ref[0])
    saved_timestep = float(m.opt.timestep)
    diverged_at = None
    report_every = max(1, (count - 1) // 100)
    last = count - 1
    try:
        for i in range(count - 1):
            if progress is not None and i % report_every == 0:
                progress(i / (count - 1))
            qpos, qvel = d.qpos.copy(), d.qvel.copy()  # the state at times[i]
            m.opt.timestep = dt = times[i + 1] - times[i]
            control.hold(d, at, motors, i, qpos[at.actuated_qpos], qvel[at.dof], dt)
            mujoco.mj_step(m, d)  # mj_forward at times[i] (the tip pose recorded), then the step
            out.record(i, qpos, qvel)
            if _diverged(d, times[i + 1]):
                diverged_at, last = float(times[i + 1]), i
                break
        else:
            mujoco.mj_forward(m, d)
            out.record(count - 1, d.qpos, d.qvel)
    finally:
        m.opt.timestep = saved_timestep
    if progress is not None:
        progress(1.0)
    return out.result(last + 1, diverged_at)


def check_reference(model, reference) -> None:
    """Refuse a reference whose joint count is not the model's."""
    if reference.q.shape[1] != model.nq:
        raise DimensionError(f"the reference has {reference.q.shape[1]} joints, the model {model.nq}")


def orientation_error(rotation: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Angle [rad] of ``R_r^T R`` from the chord ``|R - R_r|_F = 2 sqrt(2) sin(angle / 2)``."""
    chord = np.linalg.norm(rotation - reference, axis=(-2, -1))
    return 2.0 * np.arcsin(np.clip(chord / (2.0 * math.sqrt(2.0)), 0.0, 1.0))


def _tracking_options(model, max_step, kp, kd, controllers) -> tuple[float, np.ndarray, np.ndarray, tuple]:
    """The largest step [s], the gains [1/s^2], [1/s] and the controllers, defaults filled in
    and checked (as :func:`simulate_tracking` takes them)."""
    max_step = sim.DEFAULT_MAX_STEP if max_step is None else max_step
    kp = sim.validate_gains(sim.DEFAULT_KP if kp is None else kp, "kp", model.nq)
    kd = sim.validate_gains(sim.DEFAULT_KD if kd is None else kd, "kd", model.nq)
    controllers = sim.CONTROLLERS if controllers is None else tuple(controllers)
    unknown = [c for c in controllers if c not in sim.CONTROLLERS]
    if unknown:
        raise InvalidChoiceError("controller", unknown[0], sim.CONTROLLERS)
    return max_step, kp, kd, controllers


def _feedforward(controller_model, controller_actuation, times: np.ndarray, q_ref: np.ndarray, v_ref: np.ndarray,
                 a_ref: np.ndarray, nq: int) -> tuple[np.ndarray, np.ndarray | None]:
    """The feedforward efforts at the step points (M, nq) [N m, N] (``rnea`` plus the actuation
    the MJCF expresses) and the controller's rotor inertia diag(armature) (or None)."""
    effort = np.asarray(controller_model.rnea(q_ref, v_ref, a_ref), dtype=float).reshape(len(times), nq)
    rotor_inertia = None
    if controller_actuation is not None:
        from psm_model.mjcf import expressed_actuation

        expressed = expressed_actuation(controller_actuation)
        effort = effort + expressed.model_effort(controller_model, q_ref, v_ref, a_ref, times)
        rotor_inertia = np.diag([expressed.coefficients.get(f"joint.{name}.armature", 0.0)
                                 for name in expressed.joint_names])
    return effort, rotor_inertia


def _tracking_result(model, controller: str, out: dict, times: np.ndarray, q_ref: np.ndarray,
                     oMtip_reference: np.ndarray, limits: tuple[np.ndarray, np.ndarray], kp, kd,
                     max_step: float) -> sim.SimulationResult:
    """One controller's :class:`~psm_model.simulation.SimulationResult` from a :func:`run`: tip
    position [m] and orientation [rad] errors, the times joints first left their limits [s] and
    their largest overshoot [rad, m]."""
    lower, upper = limits
    names = tuple(model.joint_names)
    q, count = out["q"], len(out["q"])
    position = np.linalg.norm(out["tip"][:, :3, 3] - oMtip_reference[:count, :3, 3], axis=1)
    angle = orientation_error(out["tip"][:, :3, :3], oMtip_reference[:count, :3, :3])
    outside = (q < lower) | (q > upper)
    left = {names[j]: float(times[int(np.argmax(outside[:, j]))]) for j in range(model.nq) if outside[:, j].any()}
    overshoot = np.maximum(np.maximum(lower - q, q - upper).max(axis=0), 0.0)
    return sim.SimulationResult(
        controller=controller, t=times[:count], q=q, v=out["v"], q_reference=q_ref[:count],
        tip_position_error=position, tip_orientation_error=angle, kp=kp, kd=kd,
        diverged_at=out["diverged_at"], max_step=max_step, left_limits=left,
        joint_names=names, units=tuple(model.joint_units), engine="mujoco", closure_error=out["closure"],
        limit_overshoot={names[j]: float(overshoot[j]) for j in range(model.nq)})


def simulate_tracking(model, reference, max_step: float | None = None, kp=None, kd=None, controllers=None,
                      progress=None, controller_model=None, plant: MujocoModel | None = None,
                      controller_actuation=None) -> dict:
    """Simulate a joint reference on the MuJoCo plant, feedforward and computed torque.

    Args:
        model: the RobotModel the plant is built from (:func:`plant_for`); its ``mass_matrix``
            scales the computed-torque correction and its FK gives the reference tip.
        reference: a :class:`psm_model.derivatives.JointReference` over the model's joints.
        max_step: the largest step [s] (default :data:`psm_model.simulation.DEFAULT_MAX_STEP`).
        kp, kd: computed-torque gains [1/s^2], [1/s], one or nq values (defaults as in
            :mod:`psm_model.simulation`).
        controllers: which of :data:`psm_model.simulation.CONTROLLERS` to run (default both).
        progress: called now and then as ``progress(controller, fraction)``, or None.
        controller_model: the RobotModel whose ``rnea(q_r, v_r, a_r)`` gives the feedforward
            efforts (default ``model``).
        plant: the MuJoCo plant (default :func:`plant_for` ``(model)``).
        controller_actuation: a :class:`psm_model.actuation.ActuationModel`, or None. The
            feedforward adds the part of it the MJCF expresses
            (:func:`psm_model.mjcf.expressed_actuation`: joint-side armature, viscous,
            Coulomb as tanh, spring), and the computed-torque correction is scaled by
            ``M(q) + diag(armature)``, so the controller believes the arm MuJoCo simulates (the
            plant has no offsets, Dahl terms, counterbalance or motor-side wrist terms, and a hard
            friction loss in place of the tanh: docs/mujoco.md).
    Returns:
        controller name -> :class:`psm_model.simulation.SimulationResult` with ``engine="mujoco"``,
        the closure error per step point and each joint's largest excursion past its limits.
    """
    max_step, kp, kd, controllers = _tracking_options(model, max_step, kp, kd, controllers)
    check_reference(model, reference)
    plant = plant_for(model) if plant is None else plant
    times, _ = sim.step_grid(reference.t, max_step)
    q_ref, v_ref, a_ref = reference(times)
    controller_model = model if controller_model is None else controller_model
    effort, rotor_inertia = _feedforward(controller_model, controller_actuation, times, q_ref, v_ref, a_ref,
                                         model.nq)
    oMtip_reference = model.forward_kinematics(q_ref, TIP_FRAME).reshape(len(times), 4, 4)
    limits = np.asarray(model.lower_limits), np.asarray(model.upper_limits)
    logger.info("simulating %d MuJoCo steps of at most %g s", len(times) - 1, max_step)
    results = {}
    for controller in controllers:
        closed = controller == "computed_torque"
        out = run(plant, model, times, q_ref, v_ref, effort, kp if closed else None, kd if closed else None,
                  progress=None if progress is None else (lambda f, c=controller: progress(c, f)),
                  rotor_inertia=rotor_inertia)
        results[controller] = _tracking_result(model, controller, out, times, q_ref, oMtip_reference, limits,
                                               kp if closed else None, kd if closed else None, max_step)
    return results
