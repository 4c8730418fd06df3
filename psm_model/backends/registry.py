"""One way to build a model: :func:`load_model(variant, backend=...) <load_model>` over every backend.

Each backend is registered here by name with the module and class that implement it; the class
has a ``from_variant(variant)`` constructor. MuJoCo is an optional extra: asking for it without
the ``mujoco`` package installed is an error that names the extra.
"""

from __future__ import annotations

import importlib
import importlib.util
from typing import Any

from psm_model.backends.base import RobotModel
from psm_model.description.variant import Variant, as_variant
from psm_model.errors import InvalidChoiceError, InvalidValueError

#: backend name -> (module, class): Pinocchio (with its mimic workarounds), the hand-written
#: product-of-exponentials / Newton-Euler module, MuJoCo on the MJCF (optional extra ``mujoco``).
_REGISTRY = {
    "pinocchio": ("psm_model.backends.pinocchio", "PsmModel"),
    "poe": ("psm_model.backends.poe.model", "PoeModel"),
    "mujoco": ("psm_model.backends.mujoco", "MujocoModel"),
}

#: The backends :func:`load_model` builds.
BACKENDS = tuple(_REGISTRY)

#: The backends that need an optional package, and the extra that installs it.
OPTIONAL = {"mujoco": "mujoco"}


def mujoco_available() -> bool:
    """Whether the optional ``mujoco`` package can be imported (the MuJoCo backend and plant need it)."""
    if importlib.util.find_spec("mujoco") is None:
        return False
    try:
        import mujoco
    except ImportError:
        return False
    return hasattr(mujoco, "MjModel")


def available_backends() -> tuple[str, ...]:
    """The registered backends whose packages are installed here."""
    return tuple(name for name in BACKENDS if name != "mujoco" or mujoco_available())


def backend_class(backend: str) -> Any:
    """The class of a registered backend, imported on first use.

    Raises:
        InvalidChoiceError: an unknown backend.
        InvalidValueError: an optional backend whose package is missing (the message names the extra).
    """
    if backend not in _REGISTRY:
        raise InvalidChoiceError("backend", backend, BACKENDS)
    if backend == "mujoco" and not mujoco_available():
        raise InvalidValueError(f"the {backend} backend needs the {backend} package: "
                                f"pip install 'psm-model[{OPTIONAL[backend]}]'")
    module, name = _REGISTRY[backend]
    return getattr(importlib.import_module(module), name)


def load_model(variant: Variant | str | None = None, *, backend: str = "pinocchio", **options) -> RobotModel:
    """Load the packaged PSM as a :class:`~psm_model.backends.base.RobotModel` of the chosen backend.

    Args:
        variant: a :class:`~psm_model.description.variant.Variant`, or the model's name
            (``"full"``, ``"simplified"``) with the other fields as keyword ``options``
            (``tool``, ``arm``, ``params``, ``prefix``, ``gravity``; see :class:`Variant`).
            None: the default variant.
        backend: one of :data:`BACKENDS`.

    Raises:
        InvalidChoiceError: an unknown backend (or model, tool, arm, parameter set).
        InvalidValueError: the MuJoCo backend without the ``mujoco`` package.
    """
    chosen = as_variant(variant, **options)
    return backend_class(backend).from_variant(chosen)
