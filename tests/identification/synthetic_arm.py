"""A synthetic "real arm" for identification tests: a known consistent set and actuation model.

The arm is the simplified model with the prior's link parameters (the rbe501 shapes at
plausible masses) and a known actuation model; its efforts along a Fourier excitation come
through the ordinary dynamics path (``rnea`` + the actuation model), not the regressor.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from psm_model import load_model
from psm_model.actuation import ActuationModel
from psm_model.constants import PSM_JOINTS
from psm_model.description.params import PARAMETER_LINKS
from psm_model.identification.fit import prior_parameters
from psm_model.identification.regressor import physical_parameters
from psm_model.io import write_csv

RATE = 200.0
PERIOD = 4.0
#: Coulomb smoothing of the true arm and the fit [rad/s, m/s]: broad enough that the friction
#: efforts stay below the metric's 4 Hz filter (sharper friction is distorted by the filter,
#: a property of the metric, not of the estimator).
SMOOTHING = {"yaw": 0.3, "pitch": 0.3, "insertion": 0.05, "roll": 1.0, "wrist_pitch": 0.5, "wrist_yaw": 0.5,
             "jaw": 0.5}
#: Dahl shapes of the true arm and the fit [1/rad; 1/m]: a friction turn-over slow enough to
#: stay below the filter too.
DAHL_SHAPE = {"yaw": 20.0, "pitch": 20.0, "insertion": 200.0, "roll": 20.0, "wrist_pitch": 20.0, "wrist_yaw": 20.0,
              "jaw": 20.0}
_SIZES = {"coulomb": 0.05, "viscous": 0.02, "offset": 0.01, "armature": 0.002, "spring": 0.003, "counterbalance": 0.3,
          "dahl": 0.02}


def write_true_set(path: Path) -> Path:
    """The true link parameters as a parameter-set YAML."""
    theta = prior_parameters()
    links = {}
    for index, link in enumerate(PARAMETER_LINKS):
        mass, com, inertia = physical_parameters(theta[10 * index:10 * index + 10])
        pairs = {"ixx": (0, 0), "iyy": (1, 1), "izz": (2, 2), "ixy": (0, 1), "ixz": (0, 2), "iyz": (1, 2)}
        links[link] = {"mass": float(mass), "com": [float(c) for c in com],
                       "inertia": {k: float(inertia[i, j]) for k, (i, j) in pairs.items()}}
    path.write_text(yaml.safe_dump({"name": "true", "links": links}))
    return path


def make_arm(folder: Path):
    """(model, true actuation model) of the synthetic arm; the set is written into ``folder``."""
    psm = load_model("simplified", params=write_true_set(folder / "true.yaml"))
    actuation = ActuationModel.zero(psm.joint_names)
    values = [_SIZES[t.term] * (0.05 if t.name in ("roll", "wrist_pitch", "wrist_yaw", "jaw") else 1.0)
              for t in actuation.terms]
    truth = actuation.with_vector(np.array(values))
    truth.smoothing.update(SMOOTHING)
    truth.dahl_shape.update(DAHL_SHAPE)
    return psm, truth


def excitation(psm, t, rng):
    """A 5-harmonic Fourier excitation inside the joint limits: q, v, a (N, 7)."""
    low, high = psm.lower_limits, psm.upper_limits
    centre, half = (low + high) / 2, 0.35 * (high - low) / 2
    w = 2 * np.pi / PERIOD
    harmonics = np.arange(1, 6)
    a = rng.normal(size=(5, psm.nq)) / harmonics[:, None]
    b = rng.normal(size=(5, psm.nq)) / harmonics[:, None]
    arg = [w * h * t[:, None] for h in harmonics]
    q = sum(a[k] * np.sin(x) + b[k] * np.cos(x) for k, x in enumerate(arg))
    v = sum(w * h * (a[k] * np.cos(x) - b[k] * np.sin(x)) for k, (h, x) in enumerate(zip(harmonics, arg)))
    acc = sum(-(w * h) ** 2 * (a[k] * np.sin(x) + b[k] * np.cos(x)) for k, (h, x) in enumerate(zip(harmonics, arg)))
    scale = half / np.max(np.abs(q), axis=0)
    return centre + q * scale, v * scale, acc * scale


def true_efforts(psm, actuation, t, q, v, a) -> np.ndarray:
    """rnea + the actuation efforts along the trajectory sampled at t, (N, 7)."""
    return np.asarray(psm.rnea(q, v, a)) + actuation.model_effort(psm, q, v, a, t)


def write_log(path: Path, psm, actuation, periods: float, seed: int, noise: float = 0.0) -> Path:
    """A log CSV (t, joints, _effort) of the arm; ``noise`` is relative to each joint's rms."""
    rng = np.random.default_rng(seed)
    t = np.arange(0, periods * PERIOD, 1 / RATE)
    q, v, a = excitation(psm, t, rng)
    effort = true_efforts(psm, actuation, t, q, v, a)
    effort = effort + noise * np.sqrt(np.mean(effort**2, axis=0)) * rng.normal(size=effort.shape)
    header = ["t", *PSM_JOINTS, *(f"{j}_effort" for j in PSM_JOINTS)]
    write_csv(path, header, np.column_stack([t, q, effort]))
    return path
