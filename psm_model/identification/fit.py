"""Identification end to end: logs in, a fitted model and its metric tables out.

:func:`identify` preprocesses the logs (the metric's filtering and rates), builds the
regressor of the chosen variant and actuation model, finds the base parameters, fits them
by weighted least squares and then (``consistent=True``, the default) by the physically
consistent semidefinite program, and returns an :class:`Identification` that can be
evaluated on other logs and exported as a parameter set (:mod:`psm_model.identification.export`).

The prior (what the data cannot see is pulled toward it) is the ``rbe501`` set's rotational
inertia shapes scaled to plausible masses, with each centre of mass at the centre of the
link's :data:`ELLIPSOIDS` entry; the masses are the Si arm's gravity-compensation masses
of sawIntuitiveResearchKit's ``PSM_Si_physical.json`` for yaw (0.994 kg), the parallelogram
(1.005 + 2.060 + 2.041 kg) and insertion (0.637 kg), and small instrument parts (0.1 kg for the
shaft, 0.01 kg for each wrist part); the actuation terms' prior is zero.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import numpy as np

from psm_model.actuation import ActuationModel, wrist_coupling
from psm_model.constants import DEFAULT_TOOL
from psm_model.description.params import PARAMETER_LINKS, load_yaml_parameter_set
from psm_model.errors import InvalidValueError
from psm_model.identification.base import BaseParameters, base_parameters
from psm_model.identification.chunked import compress, predictions
from psm_model.identification.estimate import (
    DEFAULT_ITERATIONS,
    DEFAULT_RIDGE,
    Bounds,
    Compressed,
    Estimate,
    consistent_fit,
    non_negative_indices,
    weighted_least_squares,
)
from psm_model.identification.logs import JointLog
from psm_model.identification.metric import (
    METRIC_ROWS,
    MetricTable,
    ProcessedLog,
    evaluate,
    metric_matrix,
    preprocess,
)
from psm_model.identification.regressor import Regressor, standard_parameters

logger = logging.getLogger(__name__)

#: Prior masses [kg] (see the module docstring).
PRIOR_MASS: dict[str, float] = {
    "yaw_link": 0.994, "pitch_link": 5.106, "insertion_link": 0.637, "roll_link": 0.1,
    "wrist_pitch_link": 0.01, "wrist_yaw_link": 0.01, "jaw_link": 0.01,
}
#: Mass bounds of the consistent fit [kg].
MASS_BOUNDS: dict[str, tuple[float, float]] = {
    "yaw_link": (0.05, 5.0), "pitch_link": (0.1, 8.0), "insertion_link": (0.05, 5.0), "roll_link": (0.005, 1.0),
    "wrist_pitch_link": (1e-4, 0.2), "wrist_yaw_link": (1e-4, 0.2), "jaw_link": (1e-4, 0.2),
}
#: Length scales of the ridge [m]: first moments scale with mass * L, inertias with mass * L^2.
LENGTH_SCALE: dict[str, float] = {
    "yaw_link": 0.1, "pitch_link": 0.1, "insertion_link": 0.1, "roll_link": 0.1,
    "wrist_pitch_link": 0.01, "wrist_yaw_link": 0.01, "jaw_link": 0.01,
}
#: Where each link's mass may lie (centre, semi-axes) [m] in its link frame (the DH frames;
#: pitch_link's is the pitch frame in both variants, the full one splitting it): generous
#: ellipsoids around the link's hardware (docs/model.md's frames): the yaw link up to the
#: parallelogram pivot (0.52 m up the yaw axis), the parallelogram within 0.45 m of its middle,
#: the instrument's housing and carriage, the shaft (0.416 m long, behind the wrist), the wrist
#: parts within 2 cm of their axes.
ELLIPSOIDS: dict[str, tuple[tuple[float, float, float], tuple[float, float, float]]] = {
    "yaw_link": ((0.0, 0.0, 0.3), (0.25, 0.25, 0.45)),
    "pitch_link": ((0.26, 0.2, 0.0), (0.45, 0.45, 0.2)),
    "insertion_link": ((0.0, 0.0, 0.1), (0.15, 0.15, 0.3)),
    "roll_link": ((0.0, 0.0, -0.21), (0.04, 0.04, 0.26)),
    "wrist_pitch_link": ((0.0, 0.0, 0.0), (0.02, 0.02, 0.02)),
    "wrist_yaw_link": ((0.0, 0.0, 0.0), (0.02, 0.02, 0.02)),
    "jaw_link": ((0.0, 0.01, 0.0), (0.02, 0.02, 0.02)),
}
#: Number of generic random states used to find the base parameters.
BASE_SAMPLES = 300


def spring_indices(labels) -> np.ndarray:
    """Indices of the actuation labels that are springs: the consistent fit keeps them >= 0
    (a negative stiffness would push a joint away from its rest position)."""
    return np.array([i for i, label in enumerate(labels) if label.endswith(".spring")], dtype=int)


def prior_parameters() -> np.ndarray:
    """theta_0 of the 70 inertial parameters (see the module docstring): per link the prior
    mass, the centre of its :data:`ELLIPSOIDS` entry as centre of mass, and rbe501's rotational
    inertia scaled by the mass ratio."""
    shapes = load_yaml_parameter_set("rbe501")
    blocks = []
    for link in PARAMETER_LINKS:
        ratio = PRIOR_MASS[link] / shapes.links[link].mass
        blocks.append(standard_parameters(PRIOR_MASS[link], ELLIPSOIDS[link][0], ratio * shapes.links[link].inertia))
    return np.concatenate(blocks)


def parameter_scales(actuation: ActuationModel, effort_rms: np.ndarray) -> np.ndarray:
    """s: physical scales of every parameter (inertial from the prior masses and lengths;
    actuation from the joint's rms effort ``effort_rms`` (7,) in joint space)."""
    scales = []
    for link in PARAMETER_LINKS:
        m, L = PRIOR_MASS[link], LENGTH_SCALE[link]
        scales += [m] + [m * L] * 3 + [m * L * L] * 6
    names = list(actuation.joint_names)
    for term in actuation.terms:
        rms = float(effort_rms[names.index(term.name)])
        scales.append(rms / 9.81 if term.term == "counterbalance" else rms)
    return np.asarray(scales)


@dataclass
class Identification:
    """A fit and what it was fitted with.

    Attributes:
        regressor: the :class:`Regressor` (model variant and actuation structure).
        base: the base-parameter map.
        estimate: the final :class:`Estimate` (consistent or weighted least squares).
        wls: the weighted-least-squares estimate (the start of the consistent fit).
        actuation: the fitted actuation model.
        train: metric table per training log.
        logs: names of the training logs.
        settings: model, tool, ridge, iterations, smoothing.
    """

    regressor: Regressor
    base: BaseParameters
    estimate: Estimate
    wls: Estimate
    actuation: ActuationModel
    train: list[MetricTable] = field(default_factory=list)
    logs: list[str] = field(default_factory=list)
    settings: dict = field(default_factory=dict)

    @property
    def theta(self) -> np.ndarray:
        """All fitted parameters."""
        return self.estimate.theta

    def predict(self, processed: ProcessedLog) -> np.ndarray:
        """Predicted joint efforts (N, 7) [N m; N] along a preprocessed log, through the regressor
        (computed in chunks of samples: :func:`psm_model.identification.chunked.predictions`)."""
        return predictions([(self.regressor, self.theta)], processed)[0]

    def evaluate(self, log: JointLog | ProcessedLog) -> MetricTable:
        """The metric of this fit on a log (raw logs are preprocessed first)."""
        processed = preprocess(log) if isinstance(log, JointLog) else log
        return evaluate(processed.effort, self.predict(processed), self.actuation.coupling, name=processed.name,
                        metric=processed.pipeline)


#: Multiples of :data:`psm_model.actuation.DEFAULT_SMOOTHING` tried by :func:`select_smoothing`.
SMOOTHING_FACTORS = (1.0, 2.0, 4.0, 8.0, 16.0, 32.0)
#: Fraction of each log fitted on by :func:`select_smoothing` (the rest is validated on).
SPLIT_FRACTION = 0.6


def select_smoothing(processed, model: str = "simplified", tool: str = DEFAULT_TOOL, factors=SMOOTHING_FACTORS,
                     fraction: float = SPLIT_FRACTION, progress=None, consistent: bool = True,
                     ridge: float = DEFAULT_RIDGE, iterations: int = DEFAULT_ITERATIONS, gravity=None,
                     dahl_shape: dict | None = None, psm=None, rigid_cache: dict | None = None) -> dict[str, float]:
    """Choose each joint's Coulomb smoothing by validation on a time split of the training logs.

    For each factor f, every joint's smoothing is f times its default; the model is fitted on
    the first ``fraction`` of every log and evaluated on the rest; each joint takes the factor
    with the smallest relative error of its metric row (the wrist joints that of their motor:
    wrist_pitch - motor 1, wrist_yaw - motor 2, jaw - motor 3). Only the training logs are used.
    Every factor's data come from one chunked pass over the heads and its predictions from one
    over the tails (:mod:`psm_model.identification.chunked`; the rigid-body columns shared).
    ``psm`` (the structure model of ``model``, ``tool``, ``gravity``) and ``rigid_cache`` (the
    base states' rigid columns) are :func:`identify`'s, to build them once; None: made here.

    Returns:
        joint -> smoothing [rad/s; m/s for insertion].
    """
    from psm_model.actuation import DEFAULT_SMOOTHING

    say = progress or (lambda text: None)
    heads = [p.select(slice(0, int(fraction * len(p)))) for p in processed]
    tails = [p.select(slice(int(fraction * len(p)), len(p))) for p in processed]
    psm = psm if psm is not None else _structure_model(model, tool, gravity)
    cache = {} if rigid_cache is None else rigid_cache  # the base states' rigid columns, shared by every factor
    regressors = [Regressor(psm, _actuation_model(psm, tool, {j: e * f for j, e in DEFAULT_SMOOTHING.items()},
                                                  dahl_shape)) for f in factors]
    coupling = regressors[0].actuation.coupling
    data = compress(regressors, heads, metric_matrix(coupling, psm.joint_names),
                    progress=lambda text: say(f"choosing the friction smoothing: {text}"))
    fits = []
    for k, (regressor, compressed) in enumerate(zip(regressors, data)):
        say(f"choosing the friction smoothing: fit {k + 1}/{len(factors)}")
        base = _base_of(regressor, psm, cache)
        fits.append((regressor, _estimates(regressor, base, compressed, heads, model, consistent, ridge,
                                           iterations)[1].theta))
    errors = np.zeros((len(fits), len(METRIC_ROWS)))
    for tail in tails:
        for k, predicted in enumerate(predictions(fits, tail)):
            errors[k] += evaluate(tail.effort, predicted, coupling, name=tail.name, metric=tail.pipeline).relative
    best = np.argmin(errors / len(tails), axis=0)
    joints = tuple(DEFAULT_SMOOTHING)  # metric rows are in this joint order (wrist joints = motors)
    chosen = {j: DEFAULT_SMOOTHING[j] * factors[best[i]] for i, j in enumerate(joints)}
    logger.info("smoothing chosen by time-split validation: %s", chosen)
    return chosen


def _chosen_smoothing(processed, smoothing, **fit_options) -> tuple[dict | None, dict | None]:
    """The Coulomb terms' tanh smoothing per joint [rad/s, m/s] (a mapping, or None for the
    defaults) and how it was chosen: for ``"auto"``, by :func:`select_smoothing` on the logs
    (with ``fit_options``, :func:`identify`'s), else None.

    Raises:
        InvalidValueError: a string other than ``"auto"``.
    """
    if not isinstance(smoothing, str):
        return smoothing, None
    if smoothing != "auto":
        raise InvalidValueError(f"smoothing must be a mapping or 'auto', got {smoothing!r}")
    chosen = select_smoothing(processed, **fit_options)
    selection = {"method": "time-split validation on the training logs", "fraction": SPLIT_FRACTION,
                 "factors_of_default": list(SMOOTHING_FACTORS)}
    return chosen, selection


def _actuation_model(psm, tool: str, smoothing: dict | None, dahl_shape: dict | None) -> ActuationModel:
    """The actuation model fitted: the tool's wrist coupling, the given smoothing [rad/s, m/s] and
    Dahl shapes [1/rad; 1/m] over the defaults of the joints not given."""
    actuation = ActuationModel(joint_names=tuple(psm.joint_names), coupling=wrist_coupling(tool), tool=str(tool))
    actuation.smoothing.update({k: float(v) for k, v in (smoothing or {}).items()})
    actuation.dahl_shape.update({k: float(v) for k, v in (dahl_shape or {}).items()})
    return ActuationModel(joint_names=actuation.joint_names, smoothing=actuation.smoothing,
                          dahl_shape=actuation.dahl_shape, coupling=actuation.coupling, tool=actuation.tool)


def _base_of(regressor: Regressor, psm, rigid_cache: dict) -> BaseParameters:
    """The base parameters of the regressor, from :data:`BASE_SAMPLES` generic (seeded) states; their
    rigid-body columns kept in ``rigid_cache`` for the next call on ``psm``."""
    rng = np.random.default_rng(0)
    # generic states; the times only make the Dahl columns generic too
    states = (psm.random_configuration(rng, BASE_SAMPLES), rng.normal(size=(BASE_SAMPLES, psm.nv)),
              rng.normal(size=(BASE_SAMPLES, psm.nv)))
    rigid = rigid_cache.get("base states")
    if rigid is None:
        rigid = regressor.rigid(*states)
        rigid_cache["base states"] = rigid  # the same seeded states on every call
    W = regressor.matrix(*states, 0.005 * np.arange(BASE_SAMPLES), rigid=rigid).reshape(-1, regressor.n_parameters)
    return base_parameters(W, labels=regressor.labels)


def _structure_model(model: str, tool: str, gravity):
    """The variant's model with the ``rbe501`` set (the regressor needs its structure only: it is
    linear in the parameters; named, so that a fit does not depend on the default set)."""
    from psm_model.backends import load_model

    kwargs = {} if gravity is None else {"gravity": gravity}
    return load_model(model, tool=tool, params="rbe501", **kwargs)


def _estimates(regressor: Regressor, base: BaseParameters, data: Compressed, processed, model: str,
               consistent: bool, ridge: float, iterations: int, say=None) -> tuple[Estimate, Estimate]:
    """The weighted least squares and the final estimate (the consistent fit's, or the same
    least squares) of the logs' compressed data."""
    say = say or (lambda text: None)
    count = sum(len(p) for p in processed)
    effort_rms = np.sqrt(sum(np.sum(np.asarray(p.effort) ** 2, axis=0) for p in processed) / count)
    prior = np.concatenate([prior_parameters(), np.zeros(regressor.n_actuation)])
    scale = parameter_scales(regressor.actuation, effort_rms)
    say("weighted least squares")
    wls = weighted_least_squares(data, base, prior, scale, iterations=iterations)
    if not consistent:
        return wls, wls
    say("consistent fit (semidefinite program)")
    return wls, consistent_fit(data, prior, scale, _bounds(regressor, regressor.actuation, model), wls.weights,
                               ridge=ridge, base=base)


def _bounds(regressor: Regressor, actuation: ActuationModel, model: str) -> Bounds:
    """The consistent fit's bounds: masses [kg], non-negative actuation coefficients and springs,
    each link's mass [kg] and length [m] scales and (but pitch_link's in the full variant) its
    ellipsoid."""
    non_negative = regressor.n_inertial + np.union1d(non_negative_indices(actuation.labels),
                                                      spring_indices(actuation.labels))
    scales = {link: (PRIOR_MASS[link], LENGTH_SCALE[link]) for link in PARAMETER_LINKS}
    # in the full variant pitch_link's parameters describe five bodies at other places
    # (the xacro's split), so its ellipsoid in the pitch frame does not apply there
    ellipsoids = {k: v for k, v in ELLIPSOIDS.items() if model == "simplified" or k != "pitch_link"}
    return Bounds(mass=MASS_BOUNDS, non_negative=non_negative, scales=scales, ellipsoids=ellipsoids)


def identify(logs, model: str = "simplified", tool: str = DEFAULT_TOOL, consistent: bool = True,
             ridge: float = DEFAULT_RIDGE, iterations: int = DEFAULT_ITERATIONS, smoothing: dict | str | None = "auto",
             gravity=None, progress=None, dahl_shape: dict | None = None) -> Identification:
    """Fit the PSM's rigid-body and actuation parameters to joint logs.

    Args:
        logs: :class:`JointLog` or :class:`ProcessedLog` objects (raw logs are preprocessed).
        model: ``"simplified"`` (default) or ``"full"``: the variant whose dynamics are fitted.
        tool: the instrument (its coupling maps the wrist motors).
        consistent: solve the physically consistent program after the least squares.
        ridge: weight of the pull toward the prior.
        iterations: weight re-estimation rounds of the least squares.
        smoothing: joint -> tanh smoothing of the Coulomb terms [rad/s, m/s] (defaults for
            joints not given; None: all defaults), or ``"auto"`` (the default, as
            ``psm-identify fit``'s): chosen by :func:`select_smoothing` on the logs.
        gravity: gravity in rcm_link [m/s^2] (default (0, 0, -9.81)).
        progress: a callable taking a one-line status, or None.
        dahl_shape: joint -> Dahl shape [1/rad; 1/m] (defaults for joints not given).

    The structure model and the base states' rigid-body columns are built once and shared with
    :func:`select_smoothing` (the logs' regressor is taken in chunks,
    :mod:`psm_model.identification.chunked`, and never held whole).
    Raises:
        IdentificationError: rank-deficient logs or a solver that did not reach its optimum.
    """
    say = progress or (lambda text: None)
    psm = _structure_model(model, tool, gravity)
    rigid_cache: dict = {}
    processed = [preprocess(log) if isinstance(log, JointLog) else log for log in logs]
    smoothing, selection = _chosen_smoothing(processed, smoothing, model=model, tool=tool, consistent=consistent,
                                             ridge=ridge, iterations=iterations, gravity=gravity, progress=progress,
                                             dahl_shape=dahl_shape, psm=psm, rigid_cache=rigid_cache)
    actuation = _actuation_model(psm, tool, smoothing, dahl_shape)
    regressor = Regressor(psm, actuation)
    say("base parameters")
    base = _base_of(regressor, psm, rigid_cache)
    say(f"regressor over {sum(len(p) for p in processed)} samples ({base.rank} base parameters)")
    (data,) = compress([regressor], processed, metric_matrix(actuation.coupling, psm.joint_names), progress=say)
    wls, estimate = _estimates(regressor, base, data, processed, model, consistent, ridge, iterations, say)
    fitted = actuation.with_vector(estimate.theta[regressor.n_inertial:])
    result = Identification(regressor=regressor, base=base, estimate=estimate, wls=wls, actuation=fitted,
                            logs=[p.name for p in processed],
                            settings={"model": model, "tool": str(tool), "ridge": ridge, "iterations": iterations,
                                      "consistent": consistent, "gravity": list(map(float, psm.gravity)),
                                      "smoothing": dict(fitted.smoothing), "smoothing_selection": selection,
                                      "dahl_shape": dict(fitted.dahl_shape)})
    result.train = [result.evaluate(p) for p in processed]
    return result
