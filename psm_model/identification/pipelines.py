"""The signal pipelines of the identification metric, by name.

- ``"4hz"`` (:func:`psm_model.identification.metric.preprocess`): a zero-phase 4th-order
  Butterworth at 4 Hz on q and the efforts, rates by central differences of the filtered q;
- ``"wang2019"`` (:func:`psm_model.identification.wang2019.preprocess_wang`): Wang et al.'s
  (RA-L 2019) own: order 6 at Wn = 2 pi 5.4 h (about 17 Hz at 200 Hz) with their padded
  filtfilt, the recorded velocity and its 5-point difference.

Both cut 200 samples at each end and compare in metric space
(:func:`psm_model.identification.metric.evaluate`); Wang et al.'s figures are for the first
1,111 samples after the cut (``MetricTable.window_relative``).
"""

from __future__ import annotations

from collections.abc import Callable

from psm_model.errors import InvalidChoiceError
from psm_model.identification.logs import JointLog
from psm_model.identification.metric import ProcessedLog, preprocess
from psm_model.identification.wang2019 import preprocess_wang

#: Pipeline name -> the preprocessing of a raw log.
PIPELINES: dict[str, Callable[[JointLog], ProcessedLog]] = {"4hz": preprocess, "wang2019": preprocess_wang}
#: The pipeline used when none is named.
DEFAULT_PIPELINE = "4hz"


def pipeline(name: str) -> Callable[[JointLog], ProcessedLog]:
    """The preprocessing called ``name`` (one of :data:`PIPELINES`).

    Raises:
        InvalidChoiceError: an unknown name (the message lists the valid ones).
    """
    try:
        return PIPELINES[name]
    except (KeyError, TypeError):
        raise InvalidChoiceError("metric", name, PIPELINES) from None


def process(log: JointLog | ProcessedLog, name: str = DEFAULT_PIPELINE) -> ProcessedLog:
    """A raw log through the pipeline ``name``; a processed log is returned as it is."""
    return pipeline(name)(log) if isinstance(log, JointLog) else log
