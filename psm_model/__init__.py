"""psm-model: the da Vinci Research Kit Patient Side Manipulator in Pinocchio and numpy.

Quick use::

    import numpy as np
    import psm_model

    psm = psm_model.load_model("full")            # Pinocchio (backend="poe": the hand-written one)
    oMtip = psm.forward_kinematics(np.zeros(7))   # tool tip in rcm_link, 4 x 4
    tau = psm.rnea(np.zeros(7), np.zeros(7), np.zeros(7))
"""

import logging

from psm_model.constants import DEFAULT_GRAVITY, PSM_JOINTS
from psm_model.description import MODELS, TOOLS, available_parameter_sets, load_parameter_set, render_urdf, urdf_path
from psm_model.errors import (
    DescriptionError,
    DimensionError,
    InputFileError,
    InvalidChoiceError,
    InvalidValueError,
    ParameterSetError,
    PsmModelError,
    UnknownFrameError,
    UnknownJointError,
    UnreachableError,
    ViewerServerError,
)
from psm_model.mimic import MimicMap
from psm_model.model import PsmModel
from psm_model.robot_model import BACKENDS, RobotModel, load_model

logging.getLogger(__name__).addHandler(logging.NullHandler())

__version__ = "0.1.0"


def __getattr__(name):
    # The hand-written backend imports yourdfpy; load it only when asked for.
    if name == "PoeModel":
        from psm_model.poe import PoeModel

        return PoeModel
    raise AttributeError(f"module 'psm_model' has no attribute {name!r}")


__all__ = [
    "BACKENDS",
    "DEFAULT_GRAVITY",
    "MODELS",
    "PSM_JOINTS",
    "TOOLS",
    "DescriptionError",
    "DimensionError",
    "InputFileError",
    "InvalidChoiceError",
    "InvalidValueError",
    "MimicMap",
    "ParameterSetError",
    "PoeModel",
    "PsmModel",
    "PsmModelError",
    "RobotModel",
    "UnknownFrameError",
    "UnknownJointError",
    "UnreachableError",
    "ViewerServerError",
    "available_parameter_sets",
    "load_model",
    "load_parameter_set",
    "render_urdf",
    "urdf_path",
]
