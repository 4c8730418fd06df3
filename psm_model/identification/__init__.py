"""Identifying a real PSM's dynamics from joint logs.

- :mod:`~psm_model.identification.logs`: reading and checking logs (``t``, joints, ``_effort``);
- :mod:`~psm_model.identification.metric`: the preprocessing and the metric, implemented once;
- :mod:`~psm_model.identification.regressor`: ``tau = Y(q, v, a) theta`` on the mimic tree;
- :mod:`~psm_model.identification.base`: base parameters by pivoted QR;
- :mod:`~psm_model.identification.estimate`: weighted least squares and the consistent SDP;
- :mod:`~psm_model.identification.fit`: the pipeline (:func:`identify`);
- :mod:`~psm_model.identification.export`: the result as a parameter set;
- :mod:`~psm_model.identification.check`: a set's metric on a log.
- :mod:`~psm_model.identification.excite`: designing the excitation trajectory to record.

Example (see docs/identification.md)::

    from psm_model.identification import identify, read_log, write_parameter_set, parameter_set_document
    fit = identify([read_log("my_log.csv")])
    table = fit.train[0].format()  # the metric table, as text
    write_parameter_set("my_arm.yaml", parameter_set_document(fit, "my_arm"))
"""

from psm_model.identification.check import Check, check_parameter_set, predict_efforts
from psm_model.identification.estimate import IdentificationError
from psm_model.identification.export import parameter_set_document, write_parameter_set
from psm_model.identification.fit import Identification, identify
from psm_model.identification.logs import JointLog, read_log
from psm_model.identification.metric import (
    WANG_2019,
    MetricTable,
    ProcessedLog,
    evaluate,
    preprocess,
)

__all__ = [
    "WANG_2019",
    "Check",
    "Identification",
    "IdentificationError",
    "JointLog",
    "MetricTable",
    "ProcessedLog",
    "check_parameter_set",
    "evaluate",
    "identify",
    "parameter_set_document",
    "predict_efforts",
    "preprocess",
    "read_log",
    "write_parameter_set",
]
