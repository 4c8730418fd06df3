"""Checking a parameter set against a log: its predicted efforts and the metric.

The prediction goes through the ordinary dynamics path, not the regressor: the set is loaded
into the model (``load_model(..., params=SET)``), the rigid-body efforts come from its
``rnea`` and the actuation efforts from the set's ``actuation:`` section, so a check also
tests that the exported set reproduces the fit.
"""

from __future__ import annotations

import os
from dataclasses import dataclass

import numpy as np

from psm_model.description.params import ParameterSet
from psm_model.description.parameter_files import load_parameter_set
from psm_model.constants import DEFAULT_TOOL
from psm_model.identification.logs import JointLog
from psm_model.identification.metric import (
    MetricTable,
    ProcessedLog,
    evaluate,
)
from psm_model.identification.pipelines import DEFAULT_PIPELINE, process


@dataclass
class Check:
    """A set's predictions along a processed log.

    Attributes:
        table: the metric.
        processed: the preprocessed log.
        predicted: predicted joint efforts (N, 7) [N m; N].
        model: the variant used.
        parameter_set: the set.
    """

    table: MetricTable
    processed: ProcessedLog
    predicted: np.ndarray
    model: str
    parameter_set: ParameterSet


def predict_efforts(model, parameter_set: ParameterSet | None, q, v, a, t=None, rigid_only: bool = False) -> np.ndarray:
    """Rigid-body efforts of ``model`` plus the set's actuation efforts, (N, nq).

    Args:
        model: a RobotModel loaded with the set.
        parameter_set: its set (for the actuation section), or None.
        q, v, a: (N, nq) SI; t: the sample times [s] (N,) (the Dahl terms need them).
        rigid_only: leave the actuation efforts out.
    """
    effort = np.asarray(model.rnea(q, v, a), dtype=float)
    actuation = None if parameter_set is None else parameter_set.actuation
    if actuation is not None and not rigid_only:
        effort = effort + actuation.model_effort(model, q, v, a, t)
    return effort


def check_parameter_set(params: str | os.PathLike | ParameterSet, log: JointLog | ProcessedLog,
                        model: str | None = None, tool: str = DEFAULT_TOOL, gravity=None,
                        metric: str = DEFAULT_PIPELINE) -> Check:
    """The metric of a parameter set on a log.

    Args:
        params: a set name, YAML path or loaded set.
        log: a raw (preprocessed here) or processed log.
        model: the variant; default the one the set was identified for, else ``"full"``.
        tool: the instrument.
        gravity: gravity in rcm_link [m/s^2] (default (0, 0, -9.81)).
        metric: the signal pipeline of a raw log (:data:`psm_model.identification.pipelines.PIPELINES`:
            ``"4hz"`` or ``"wang2019"``); a processed log keeps its own.
    """
    from psm_model.backends import load_model

    parameter_set = params if isinstance(params, ParameterSet) else load_parameter_set(params)
    variant = model or parameter_set.identified_for or "full"
    kwargs = {} if gravity is None else {"gravity": gravity}
    psm = load_model(variant, tool=tool, params=parameter_set.path, **kwargs)
    processed = process(log, metric)
    predicted = predict_efforts(psm, parameter_set, processed.q, processed.velocity, processed.acceleration,
                                processed.t)
    coupling = parameter_set.actuation.coupling if parameter_set.actuation is not None else None
    table = evaluate(processed.effort, predicted, coupling, name=processed.name, metric=processed.pipeline)
    return Check(table=table, processed=processed, predicted=predicted, model=variant, parameter_set=parameter_set)
