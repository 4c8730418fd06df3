"""A test plant for the wrench estimator: the arm under a PD loop, a known wrench at a frame.

Independent of psm_model.wrench: the plant is :class:`psm_model.simulation.ActuatedPlant` (the
model's forward dynamics with the whole actuation model, Dahl states integrated) under
Runge-Kutta 4 at 1 kHz, the control efforts held over each step (zero-order hold, like the
dVRK's 1 kHz loop), ``tau = ID_nominal(q_r, v_r, a_r) + M_nominal(q) (Kp e + Kd de/dt)``, and
``J(q)^T F(t)`` of the applied wrench F added to the plant's efforts. The plant's link masses
and inertias and its friction are perturbed from the estimator's set.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

import psm_model
from psm_model.simulation import ActuatedPlant

RATE = 1000.0
Q_MID = np.array([0.15, 0.1, 0.13, 0.2, 0.1, -0.1, 0.4])
AMPLITUDE = np.array([0.25, 0.2, 0.03, 0.4, 0.3, 0.3, 0.2])
FREQUENCY = np.array([0.31, 0.43, 0.37, 0.53, 0.47, 0.59, 0.41])
KP, KD = 400.0, 40.0


def perturbed_set(path: Path, rng: np.random.Generator, fraction: float = 0.10, name: str = "wpi2018") -> Path:
    """The set ``name`` with every link's mass and inertia and every friction coefficient scaled
    by 1 +- ``fraction`` (seeded random signs), written to ``path``."""
    from psm_model.description.params import resolve_parameter_set

    document = yaml.safe_load(resolve_parameter_set(name).read_text())
    for entry in document["links"].values():
        scale = 1.0 + fraction * float(rng.choice([-1.0, 1.0]))
        entry["mass"] *= scale
        entry["inertia"] = {k: v * scale for k, v in entry["inertia"].items()}
    for side in ("joints", "motors"):
        for terms in document["actuation"][side].values():
            for term in ("coulomb", "viscous", "dahl"):
                if term in terms:
                    terms[term] *= 1.0 + fraction * float(rng.choice([-1.0, 1.0]))
    path.write_text(yaml.safe_dump(document))
    return path


def reference(t: np.ndarray):
    """Smooth joint sinusoids about Q_MID: q, v, a (N, 7)."""
    w = 2 * np.pi * FREQUENCY
    phase = w * t[:, None]
    return (Q_MID + AMPLITUDE * np.sin(phase), AMPLITUDE * w * np.cos(phase), -AMPLITUDE * w ** 2 * np.sin(phase))


def simulate(plant_model, nominal_model, nominal_actuation, wrench_of_t, duration: float, frame: str = "tool_cp_link",
             noise=None, rng: np.random.Generator | None = None):
    """Run the loop; returns t, q, v, measured tau (the commanded efforts plus noise) and F(t).

    Args:
        plant_model: the (perturbed) RobotModel whose set's actuation is the plant's.
        nominal_model, nominal_actuation: the controller's model (the estimator's set).
        wrench_of_t: t -> (6,) the wrench the environment applies at ``frame`` [N; N m], rcm_link axes.
        noise: per-joint standard deviation of the effort noise [N m; N], or None.
    """
    from psm_model.wrench.plant_model import EstimatorModel

    plant = ActuatedPlant(plant_model, plant_model.variant.parameter_set.actuation)
    controller = EstimatorModel(nominal_model, nominal_actuation)
    count = int(round(duration * RATE)) + 1
    t = np.arange(count) / RATE
    q_r, v_r, a_r = reference(t)
    h = 1.0 / RATE
    q, v = q_r[0].copy(), v_r[0].copy()
    z = plant.form.initial_dahl(v)
    zc = controller.initial_dahl(v_r[0])
    out_q, out_v, out_tau = (np.empty((count, 7)) for _ in range(3))
    applied = np.empty((count, 6))

    def derivative(qk, vk, zk, tau, force):
        external = plant_model.frame_jacobian(qk, frame=frame).T @ force
        return vk, plant.acceleration(qk, vk, tau + external, zk), plant.form.dahl_rate(vk, zk)

    for k in range(count):
        force = np.asarray(wrench_of_t(t[k]), dtype=float)
        if k:
            zc = controller.dahl_step(zc, v_r[k], h)
        feedforward = controller.effort(q_r[k], v_r[k], a_r[k], zc)
        tau = feedforward + controller.momentum_matrix(q) @ (KP * (q_r[k] - q) + KD * (v_r[k] - v))
        out_q[k], out_v[k], out_tau[k], applied[k] = q, v, tau, force
        k1 = derivative(q, v, z, tau, force)
        k2 = derivative(q + 0.5 * h * k1[0], v + 0.5 * h * k1[1], z + 0.5 * h * k1[2], tau, force)
        k3 = derivative(q + 0.5 * h * k2[0], v + 0.5 * h * k2[1], z + 0.5 * h * k2[2], tau, force)
        k4 = derivative(q + h * k3[0], v + h * k3[1], z + h * k3[2], tau, force)
        q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        z = np.clip(z + h / 6 * (k1[2] + 2 * k2[2] + 2 * k3[2] + k4[2]), -1.0, 1.0)
    if noise is not None:
        out_tau = out_tau + (rng or np.random.default_rng(0)).normal(0.0, noise, out_tau.shape)
    return t, out_q, out_v, out_tau, applied


def load_pair(tmp_path: Path, seed: int = 3):
    """The estimator's model (wpi2018, simplified) and a plant perturbed by 10 % from it."""
    nominal = psm_model.load_model("simplified", params="wpi2018")
    perturbed = perturbed_set(tmp_path / "perturbed.yaml", np.random.default_rng(seed))
    plant = psm_model.load_model("simplified", params=str(perturbed))
    return nominal, plant
