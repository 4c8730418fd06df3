"""psm-model: the da Vinci Research Kit Patient Side Manipulator in Pinocchio and numpy.

Quick use::

    import numpy as np
    import psm_model

    psm = psm_model.load_model("full")            # Pinocchio (backend="poe": the hand-written one)
    oMtip = psm.forward_kinematics(np.zeros(7))   # tool tip in rcm_link, 4 x 4
    tau = psm.rnea(np.zeros(7), np.zeros(7), np.zeros(7))

The names below are imported when first used (``import psm_model`` itself is cheap: the
console scripts install their signal handlers before numpy and Pinocchio load).
"""

from __future__ import annotations

import importlib
import logging
from typing import TYPE_CHECKING

logging.getLogger(__name__).addHandler(logging.NullHandler())

__version__ = "0.1.0"

#: public name -> the module that defines it
_EXPORTS = {
    "DEFAULT_GRAVITY": "psm_model.constants",
    "PSM_JOINTS": "psm_model.constants",
    "MODELS": "psm_model.description",
    "TOOLS": "psm_model.description",
    "available_parameter_sets": "psm_model.description",
    "load_parameter_set": "psm_model.description",
    "render_urdf": "psm_model.description",
    "urdf_path": "psm_model.description",
    "DescriptionError": "psm_model.errors",
    "DimensionError": "psm_model.errors",
    "InputFileError": "psm_model.errors",
    "InvalidChoiceError": "psm_model.errors",
    "InvalidValueError": "psm_model.errors",
    "ParameterSetError": "psm_model.errors",
    "PsmModelError": "psm_model.errors",
    "UnknownFrameError": "psm_model.errors",
    "UnknownJointError": "psm_model.errors",
    "UnreachableError": "psm_model.errors",
    "ViewerServerError": "psm_model.errors",
    "MimicMap": "psm_model.mimic",
    "PsmModel": "psm_model.backends.pinocchio",
    "PoeModel": "psm_model.backends.poe",
    "BACKENDS": "psm_model.backends",
    "RobotModel": "psm_model.backends",
    "load_model": "psm_model.backends",
    "Variant": "psm_model.description.variant",
}

if TYPE_CHECKING:  # the same names, for type checkers and editors
    from psm_model.constants import DEFAULT_GRAVITY, PSM_JOINTS
    from psm_model.description import (MODELS, TOOLS, available_parameter_sets, load_parameter_set, render_urdf,
                                       urdf_path)
    from psm_model.errors import (DescriptionError, DimensionError, InputFileError, InvalidChoiceError,
                                  InvalidValueError, ParameterSetError, PsmModelError, UnknownFrameError,
                                  UnknownJointError, UnreachableError, ViewerServerError)
    from psm_model.description.variant import Variant
    from psm_model.mimic import MimicMap
    from psm_model.backends.pinocchio import PsmModel
    from psm_model.backends.poe import PoeModel
    from psm_model.backends import BACKENDS, RobotModel, load_model


def __getattr__(name: str):
    module = _EXPORTS.get(name)
    if module is None:
        raise AttributeError(f"module 'psm_model' has no attribute {name!r}")
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value  # imported once
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_EXPORTS])


__all__ = [
    "BACKENDS",
    "DEFAULT_GRAVITY",
    "DescriptionError",
    "DimensionError",
    "InputFileError",
    "InvalidChoiceError",
    "InvalidValueError",
    "MODELS",
    "MimicMap",
    "PSM_JOINTS",
    "ParameterSetError",
    "PoeModel",
    "PsmModel",
    "PsmModelError",
    "RobotModel",
    "TOOLS",
    "UnknownFrameError",
    "UnknownJointError",
    "UnreachableError",
    "Variant",
    "ViewerServerError",
    "available_parameter_sets",
    "load_model",
    "load_parameter_set",
    "render_urdf",
    "urdf_path",
]
