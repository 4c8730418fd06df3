"""The parameter set of a command: which variant it picks, and the one line saying which set it used.

Every command with ``--params`` (default :data:`psm_model.constants.DEFAULT_PARAMETER_SET`)
uses the variant the set was identified for unless ``--model`` says otherwise, then with a
warning (the identified efforts hold for that variant only); sets identified for none
(``rbe501``) use ``full``. Each command says, in one stderr line, which set it used.
"""

from __future__ import annotations

import argparse
import sys

from psm_model.cli._common import readable_params, warn
from psm_model.constants import DEFAULT_GRAVITY
from psm_model.description.params import ParameterSet
from psm_model.description.parameter_files import load_parameter_set
from psm_model.description.variant import Variant

#: The variant of a set identified for none.
FALLBACK_MODEL = "full"


def model_default_from_set(parser: argparse.ArgumentParser) -> None:
    """Make ``--model`` default to None: :func:`choose_model` then takes the set's variant."""
    for action in parser._actions:
        if "--model" in action.option_strings:
            action.default = None
            action.help = action.help.replace(f"(default: {FALLBACK_MODEL})",
                                              "(default: the variant the parameter set was identified for, else "
                                              f"{FALLBACK_MODEL})")


def choose_model(requested: str | None, parameter_set: ParameterSet) -> str:
    """The variant: ``requested`` if given (warning when the set was identified for another),
    else the set's own, else :data:`FALLBACK_MODEL`."""
    model = requested or parameter_set.identified_for or FALLBACK_MODEL
    if parameter_set.identified_for not in (None, model):
        warn(f"the parameter set {parameter_set.name!r} was identified for the {parameter_set.identified_for} "
             f"variant; with --model {model} its efforts are not the identified arm's")
    return model


def say_parameter_set(program: str, parameter_set: ParameterSet, model: str) -> None:
    """One stderr line: the set used, what it is, and the variant."""
    kind = (f"identified for the {parameter_set.identified_for} variant" if parameter_set.identified_for
            else "not identified from measurements")
    actuation = "with" if parameter_set.actuation is not None else "without"
    print(f"{program}: parameter set {parameter_set.name} ({kind}, {actuation} actuation terms); model {model}",
          file=sys.stderr)


def variant_from_args(args: argparse.Namespace) -> Variant:
    """The command's :class:`~psm_model.description.variant.Variant`, built once from its options.

    Reads ``--model`` (default: the set's own variant, :func:`choose_model`), ``--tool``,
    ``--arm`` and, where the command has them, ``--params`` (read and validated once, a pipe
    included), ``--prefix`` and ``--gravity``.
    """
    with readable_params(getattr(args, "params", None)) as params:
        parameter_set = load_parameter_set(params, model=args.model or FALLBACK_MODEL, tool=args.tool, arm=args.arm)
    args.model = choose_model(args.model, parameter_set)
    return Variant.make(args.model, args.tool, prefix=getattr(args, "prefix", "") or "", params=parameter_set,
                        arm=args.arm, gravity=getattr(args, "gravity", None) or DEFAULT_GRAVITY)
