"""Re-identifying only the actuation terms of a set on a short recording, the rigid bodies kept.

An instrument's friction changes between recording days (docs/identification.md, drift);
its rigid bodies do not. :func:`refit` keeps a set's links and its actuation structure (the
Coulomb smoothing and Dahl shapes) and fits every actuation coefficient (Coulomb, viscous,
offset, rotor inertia, spring, Dahl, the counterbalance) to

    tau_measured - rnea_set(q, v, a) = Y_act(q, v, a, t) x

in metric space (the arm joints, the wrist motors through A^T), each metric row weighted by
the inverse of its residual rms (four rounds, as the full fit), with a small ridge toward the
base set's values (so that what the recording cannot see stays where it was) and Coulomb,
viscous, rotor inertia, Dahl, counterbalance and spring coefficients non-negative (a bounded
linear least-squares problem, ``scipy.optimize.lsq_linear``). Units: SI; efforts N m (N).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import lsq_linear

from psm_model.actuation import ActuationModel, axis_gravity
from psm_model.description.params import ParameterSet
from psm_model.identification.estimate import (
    DEFAULT_ITERATIONS,
    Compressed,
    IdentificationError,
    non_negative_indices,
)
from psm_model.identification.fit import spring_indices
from psm_model.identification.metric import MetricTable, ProcessedLog, evaluate, metric_matrix

logger = logging.getLogger(__name__)

#: Weight of the pull toward the base set's coefficients (relative, per scaled coefficient).
REFIT_RIDGE = 1e-4


@dataclass
class Refit:
    """A set's actuation refitted.

    Attributes:
        base: the set whose rigid bodies (and actuation structure) were kept.
        actuation: the refitted actuation model.
        model: the variant (the base set's).
        sigma: per-metric-row rms residual of the fit [N m; N], (7,).
        psm: the model (a RobotModel) loaded with the base set.
        train: metric tables on the training data.
        logs: names of the training data.
    """

    base: ParameterSet
    actuation: ActuationModel
    model: str
    sigma: np.ndarray
    psm: Any = None
    train: list[MetricTable] = field(default_factory=list)
    logs: list[str] = field(default_factory=list)

    def predict(self, processed: ProcessedLog) -> np.ndarray:
        """Predicted joint efforts (N, 7) [N m; N]: the base set's rigid bodies plus the refitted actuation."""
        rigid = np.asarray(self.psm.rnea(processed.q, processed.velocity, processed.acceleration))
        return rigid + self.actuation.model_effort(self.psm, processed.q, processed.velocity,
                                                   processed.acceleration, processed.t)

    def evaluate(self, processed: ProcessedLog) -> MetricTable:
        """The metric on a processed log."""
        return evaluate(processed.effort, self.predict(processed), self.actuation.coupling, name=processed.name,
                        metric=processed.pipeline)


def _columns(psm, structure: ActuationModel, processed: ProcessedLog, P: np.ndarray):
    along = axis_gravity(psm, processed.q) if any(t.term == "counterbalance" for t in structure.terms) else None
    Y = structure.regressor(processed.q, processed.velocity, processed.acceleration, along, processed.t)
    rigid = np.asarray(psm.rnea(processed.q, processed.velocity, processed.acceleration))
    return np.einsum("ij,njk->nik", P, Y), (processed.effort - rigid) @ P.T


def _solve(data: Compressed, x0: np.ndarray, scale: np.ndarray, lower: np.ndarray, iterations: int,
           ridge: float) -> tuple[np.ndarray, np.ndarray]:
    """Iteratively re-weighted, bounded, ridge-regularised least squares on the compressed rows
    (variables scaled by ``scale``)."""
    weights = 1.0 / np.maximum(data.b_rms, 1e-12)
    norm = np.sqrt(data.count * len(weights))
    for _ in range(max(1, int(iterations))):
        Aw, bw = data.weighted(weights)
        stacked = np.vstack([Aw * scale[None, :] / norm, np.sqrt(ridge) * np.eye(len(x0))])
        target = np.concatenate([bw / norm, np.sqrt(ridge) * x0 / scale])
        result = lsq_linear(stacked, target, bounds=(lower / scale, np.full(len(x0), np.inf)), method="bvls")
        if not result.success:
            raise IdentificationError(f"the actuation refit did not converge: {result.message}")
        x = result.x * scale
        sigma = data.sigma(x)
        weights = 1.0 / np.maximum(sigma, 1e-9 * data.b_rms + 1e-300)
    return x, sigma


def refit(base: ParameterSet, logs: list[ProcessedLog], model: str | None = None, tool: str = "400006",
          gravity=None, iterations: int = DEFAULT_ITERATIONS, ridge: float = REFIT_RIDGE, progress=None) -> Refit:
    """Refit a set's actuation coefficients to processed logs, its rigid bodies kept (module docstring).

    Args:
        base: a parameter set with an ``actuation:`` section (its structure is kept).
        logs: processed logs (:mod:`psm_model.identification.pipelines`).
        model: the variant (default: the one the set was identified for, else ``"full"``).
        tool: the instrument; gravity: in rcm_link [m/s^2] (default (0, 0, -9.81)).
        iterations: weight re-estimation rounds; ridge: the pull toward the base values.
        progress: a callable taking a one-line status, or None.
    Raises:
        IdentificationError: the set has no actuation section, or the solver failed.
    """
    from psm_model.backends import load_model

    say = progress or (lambda text: None)
    if base.actuation is None:
        raise IdentificationError(f"{base.path}: the set {base.name!r} has no actuation section to refit")
    variant = model or base.identified_for or "full"
    kwargs = {} if gravity is None else {"gravity": gravity}
    psm = load_model(variant, tool=tool, params=base.path, **kwargs)
    structure = base.actuation
    P = metric_matrix(structure.coupling, psm.joint_names)
    say(f"actuation columns over {sum(len(p) for p in logs)} samples")
    parts = [_columns(psm, structure, p, P) for p in logs]
    data = Compressed.of(np.concatenate([a for a, _ in parts]), np.concatenate([b_ for _, b_ in parts]))
    x0 = structure.vector
    effort_rms = np.sqrt(np.mean(np.concatenate([p.effort for p in logs]) ** 2, axis=0))
    names = list(structure.joint_names)
    scale = np.array([effort_rms[names.index(t.name)] / (9.81 if t.term == "counterbalance" else 1.0)
                      for t in structure.terms])
    lower = np.full(len(x0), -np.inf)
    lower[np.union1d(non_negative_indices(structure.labels), spring_indices(structure.labels))] = 0.0
    x0 = np.maximum(x0, lower)
    say("bounded weighted least squares")
    x, sigma = _solve(data, x0, scale, lower, iterations, ridge)
    logger.info("actuation refit: sigma %s", np.array2string(sigma, precision=4))
    result = Refit(base=base, actuation=structure.with_vector(x), model=variant, sigma=sigma, psm=psm,
                   logs=[p.name for p in logs])
    result.train = [result.evaluate(p) for p in logs]
    return result


def refit_document(result: Refit, name: str, validation=()) -> dict:
    """The parameter-set document of a refit: the base set's document with the refitted
    ``actuation:`` section, the new name and source, and an ``identification.refit`` record
    (base, training data, method, metric tables on them and on ``validation``)."""
    import yaml

    from psm_model.identification.export import _round, _table

    document = yaml.safe_load(result.base.path.read_text(encoding="utf-8"))
    actuation = result.actuation.to_dict()
    for entries in (actuation["joints"], actuation["motors"]):
        for terms in entries.values():
            for key, value in terms.items():
                terms[key] = _round(value)
    document["name"] = name
    document["source"] = (f"{document.get('source', result.base.name)}; actuation refitted by psm-identify refit on "
                          f"{', '.join(result.logs)} (rigid bodies of {result.base.name} kept)")
    identification = document.setdefault("identification", {"model": result.model, "tool": result.actuation.tool})
    identification["refit"] = {
        "base": result.base.name, "logs": list(result.logs), "method": "bounded weighted least squares (actuation only)",
        "metric": {"train": [_table(t) for t in result.train], "validation": [_table(t) for t in validation]},
    }
    document["actuation"] = actuation
    return document
