"""A model's identity: :class:`Variant`, the one value every loader takes.

A variant names one PSM model: the kinematic model (``full`` or ``simplified``), the
instrument, the arm (Classic or Si), the parameter set (read and validated once, here), the link
and joint name prefix and the gravity vector in ``rcm_link``. Commands build it once from their
options (:func:`as_variant`); the URDF renderer, the MJCF writer and every backend
(:func:`psm_model.backends.load_model`) take it as it is, so no file is read twice and no
option is checked in two places (robot_descriptions' one name through every loader).
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass, field, replace
from pathlib import Path

from psm_model._files import display_path
from psm_model.constants import DEFAULT_ARM, DEFAULT_GRAVITY, DEFAULT_MODEL, DEFAULT_TOOL, MAX_GRAVITY
from psm_model.description.instruments import available_instruments, get_instrument
from psm_model.description.mounting import mounting_gravity
from psm_model.description.params import ParameterSet
from psm_model.description.parameter_files import load_parameter_set
from psm_model.errors import DimensionError, InvalidChoiceError, InvalidValueError

logger = logging.getLogger(__name__)

#: Model variants: the parallelogram as mimic joints, or the report's serial chain.
MODELS = ("full", "simplified")
#: Instruments: every part of the catalogue (``urdf/instruments.yaml``; default
#: :data:`~psm_model.constants.DEFAULT_TOOL`, the Large Needle Driver).
TOOLS = available_instruments()
#: Arms: the Classic PSM and the PSM Si (its insertion offset and joint limits).
ARMS = ("classic", "si")

#: Rendered in place of a non-empty prefix, then replaced by it (xacro sees only this word).
PREFIX_TOKEN = "PsmModelPrefixPlaceholderQx"


class _InvalidPrefixError(InvalidChoiceError):
    """A link and joint name prefix with spaces or XML characters (an InvalidChoiceError whose
    message says "invalid", as there is no list of valid prefixes)."""

    def __init__(self, prefix: object):
        super().__init__("prefix", prefix, ["a string without spaces or XML characters"])
        self.args = (f"invalid prefix {display_path(repr(prefix))}: link and joint name prefixes cannot hold "
                     "spaces, control characters or any of < > & \" '",)


def check_prefix(prefix: object) -> str:
    """``prefix`` if it is a usable link and joint name prefix; :class:`InvalidChoiceError` otherwise."""
    if not isinstance(prefix, str) or not prefix.isprintable() or any(
            c.isspace() or c in "<>&\"'" for c in prefix) or PREFIX_TOKEN in prefix or len(prefix) > 200:
        raise _InvalidPrefixError(prefix)
    return prefix


def check_gravity(gravity) -> tuple[float, float, float]:
    """Gravity as three finite floats of magnitude at most :data:`MAX_GRAVITY` [m/s^2].

    Raises:
        DimensionError: not three components.
        InvalidValueError: not numbers, not finite, or larger than 100 g.
    """
    try:
        vector = tuple(float(g) for g in gravity)
    except (TypeError, ValueError):
        raise InvalidValueError(f"gravity must be three numbers [m/s^2], got {gravity!r:.80}") from None
    if len(vector) != 3:
        raise DimensionError(f"gravity must have 3 components [m/s^2], got {len(vector)}")
    if not all(math.isfinite(g) for g in vector):
        raise InvalidValueError(f"gravity must be three finite numbers [m/s^2], got {vector!r:.80}")
    if math.hypot(*vector) > MAX_GRAVITY:
        raise InvalidValueError(f"gravity {math.hypot(*vector):.3g} m/s^2 is above {MAX_GRAVITY:g} m/s^2 (100 g)")
    return (vector[0], vector[1], vector[2])


@dataclass(frozen=True)
class Variant:
    """One PSM model: what to build, validated (use :meth:`make`).

    Attributes:
        model: ``"full"`` or ``"simplified"``.
        tool: a catalogued instrument part (:data:`TOOLS`), e.g. ``"400006"``.
        prefix: prepended to every link and joint name.
        params: path of the (validated) parameter set.
        arm: ``"classic"`` or ``"si"``.
        gravity: gravity in ``rcm_link``, [m/s^2].
        parameter_set: the parameter set itself, read once (not part of equality).
    """

    model: str = DEFAULT_MODEL
    tool: str = DEFAULT_TOOL
    prefix: str = ""
    params: Path | None = None
    arm: str = DEFAULT_ARM
    gravity: tuple[float, float, float] = DEFAULT_GRAVITY
    parameter_set: ParameterSet | None = field(default=None, compare=False, repr=False)

    @classmethod
    def make(
        cls,
        model: str | None = None,
        tool: str | int = DEFAULT_TOOL,
        prefix: str = "",
        params: str | os.PathLike | ParameterSet | None = None,
        arm: str = DEFAULT_ARM,
        gravity=DEFAULT_GRAVITY,
        mounting_pitch: float | None = None,
    ) -> Variant:
        """Validate the arguments and read and validate the parameter set (once).

        ``model`` None (the default) takes the variant the parameter set was identified for
        (``wpi2018``: simplified), else :data:`~psm_model.constants.DEFAULT_MODEL`; a model other
        than the set's is logged (the commands warn).

        ``mounting_pitch`` [rad], when given, sets the gravity as the dVRK controller does
        (:func:`psm_model.description.mounting.mounting_gravity`), in place of ``gravity``.

        Raises:
            InvalidChoiceError: an unknown model, tool, arm or parameter-set name, or a prefix
                with spaces or XML characters ("invalid prefix ...").
            InvalidValueError: a gravity vector that is not three finite numbers of at most 100 g.
            ParameterSetError: a parameter file that is not physical.
        """
        if model is not None and model not in MODELS:
            raise InvalidChoiceError("model", model, MODELS)
        part = get_instrument(tool).part  # InvalidChoiceError listing the catalogue
        if arm not in ARMS:
            raise InvalidChoiceError("arm", arm, ARMS)
        check_prefix(prefix)
        if mounting_pitch is not None:
            if tuple(gravity) != DEFAULT_GRAVITY:
                raise InvalidValueError("give the gravity or the mounting pitch, not both")
            gravity = mounting_gravity(mounting_pitch)
        vector = check_gravity(gravity)
        parameter_set = params if isinstance(params, ParameterSet) else load_parameter_set(
            params, model=model or DEFAULT_MODEL, tool=part, arm=arm)  # a gravity file is reduced to this variant
        if model is None:  # the variant the set was identified for, else the default
            model = parameter_set.identified_for or DEFAULT_MODEL
        elif parameter_set.identified_for not in (None, model):
            logger.info("the parameter set %r was identified for the %s variant; with model %s its efforts are "
                        "not the identified arm's", parameter_set.name, parameter_set.identified_for, model)
        return cls(model=model, tool=part, prefix=prefix, params=parameter_set.path, arm=arm, gravity=vector,
                   parameter_set=parameter_set)

    def with_gravity(self, gravity) -> Variant:
        """The same variant under another gravity vector [m/s^2] (checked)."""
        return replace(self, gravity=check_gravity(gravity))

    def resolved_parameter_set(self) -> ParameterSet:
        """The parameter set (the one read by :meth:`make`, else read now)."""
        if self.parameter_set is not None:
            return self.parameter_set
        return load_parameter_set(self.params, model=self.model, tool=self.tool, arm=self.arm)

    def mappings(self) -> dict[str, str]:
        """The xacro ``name:=value`` arguments but the files (the prefix as a placeholder word, see
        :mod:`psm_model.description.render`; ``params`` and ``instruments`` are the private copies
        :func:`~psm_model.description.xacro_run.run_xacro` writes)."""
        return {
            "model": self.model,
            "tool": self.tool,
            "arm": self.arm,
            "prefix": PREFIX_TOKEN if self.prefix else "",
        }


def as_variant(variant: Variant | str | None = None, **options) -> Variant:
    """A :class:`Variant` from a variant (returned as it is), or from a model name and options.

    Args:
        variant: a Variant (then ``options`` may only be empty), a model name (or ``model=``
            among the options), or None (the default model).
        options: ``tool``, ``prefix``, ``params``, ``arm``, ``gravity``, ``mounting_pitch`` as for
            :meth:`Variant.make`.

    Raises:
        InvalidChoiceError: an unknown option or value.
    """
    if isinstance(variant, Variant):
        if options:
            unknown = ", ".join(sorted(options))
            raise InvalidChoiceError("option beside a Variant", unknown, ["none: give them to Variant.make"])
        return variant
    if "model" in options:  # load_model(model="simplified") reads as well as load_model("simplified")
        if variant is not None:
            raise InvalidChoiceError("model given twice", options["model"], ["the first argument or model="])
        variant = options.pop("model")
    if isinstance(variant, Variant):
        raise InvalidChoiceError("model", variant, MODELS)
    known = ("tool", "prefix", "params", "arm", "gravity", "mounting_pitch")
    for name in options:
        if name not in known:
            raise InvalidChoiceError("variant option", name, known)
    return Variant.make(variant, **options)
