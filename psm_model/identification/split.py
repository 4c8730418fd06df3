"""Held-out time splits: fit on the first part of a log, test on the rest, in every pipeline.

Both pipelines (:mod:`psm_model.identification.pipelines`) cut the same 200 samples at each
end, so their processed logs have the same samples and one index splits them alike: the head
(the first ``fraction`` of the processed samples) is fitted on, the tail is tested on, in
each pipeline. A tail's name says which part it is, e.g. ``log.csv [60 %:]``.
"""

from __future__ import annotations

from psm_model.errors import InvalidValueError
from psm_model.identification.logs import JointLog
from psm_model.identification.metric import MetricTable, ProcessedLog
from psm_model.identification.pipelines import PIPELINES, process


def _cut(processed: ProcessedLog, fraction: float) -> int:
    if not 0.0 < fraction < 1.0:
        raise InvalidValueError(f"the split fraction must lie in (0, 1), got {fraction!r}")
    cut = int(fraction * len(processed))
    if cut < 100 or len(processed) - cut < 100:
        raise InvalidValueError(f"a split at {fraction:g} of {processed.name}'s {len(processed)} processed samples "
                                "leaves fewer than 100 on one side")
    return cut


def _named(processed: ProcessedLog, label: str) -> ProcessedLog:
    return ProcessedLog(processed.t, processed.q, processed.velocity, processed.acceleration, processed.effort,
                        f"{processed.name} [{label}]", processed.pipeline)


def time_split(log: JointLog, fraction: float, pipeline: str = "4hz") -> tuple[ProcessedLog, ProcessedLog]:
    """(head, tail) of a log through ``pipeline``: the first ``fraction`` of its processed
    samples and the rest.

    Raises:
        InvalidValueError: a fraction outside (0, 1) or one that leaves under 100 samples.
    """
    processed = process(log, pipeline)
    cut = _cut(processed, fraction)
    percent = f"{100 * fraction:.3g} %"
    return (_named(processed.select(slice(0, cut)), f":{percent}"),
            _named(processed.select(slice(cut, len(processed))), f"{percent}:"))


def held_out_tables(fit, logs, fraction: float | None, pipelines=tuple(PIPELINES)) -> list[MetricTable]:
    """The metric of ``fit`` (an :class:`~psm_model.identification.fit.Identification`) on
    every log's tail after ``fraction`` (None: the whole log), in each pipeline (pipelines
    needing recorded velocities are skipped for logs without them)."""
    tables = []
    for log in logs:
        for name in pipelines:
            if name == "wang2019" and log.velocity is None:
                continue
            tables.append(fit.evaluate(process(log, name) if fraction is None else time_split(log, fraction, name)[1]))
    return tables
