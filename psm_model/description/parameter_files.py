"""A parameter file of either kind, read for a variant: our YAML sets or the dVRK controller's
gravity files.

A YAML set (:mod:`psm_model.description.params`) stands alone; a controller gravity file
(:mod:`psm_model.description.saw_gc`) holds the controller's own 7-row chain, and becomes a set
only for a variant, by reducing its bodies onto the variant's links
(:mod:`psm_model.description.saw_params`). This module tells them apart and hands each to its
reader, so every ``--params`` and ``load_model(params=...)`` takes both.
"""

from __future__ import annotations

import os

from psm_model.constants import DEFAULT_ARM, DEFAULT_MODEL, DEFAULT_TOOL
from psm_model.description import saw_gc
from psm_model.description.params import ParameterSet, parse_yaml_parameter_set, read_parameter_file
from psm_model.description.saw_params import gravity_parameter_set


def load_parameter_set(name_or_path: str | os.PathLike | None = None, *, model: str = DEFAULT_MODEL,
                       tool: str = DEFAULT_TOOL, arm: str = DEFAULT_ARM) -> ParameterSet:
    """Read and validate a parameter set.

    Args:
        name_or_path: a shipped set's name, a YAML file, or a dVRK controller gravity file
            (``.json``); None for the default set (:func:`~psm_model.description.params.resolve_parameter_set`).
        model, tool, arm: the variant a gravity file is reduced to; a YAML set does not depend on them.

    Raises:
        InvalidChoiceError: an unknown name.
        ParameterSetError: an unreadable file or one that fails validation; the message names
            the file and the link (or row).
    """
    path, payload, label = read_parameter_file(name_or_path)
    if saw_gc.looks_like_gravity_file(path, payload):
        return gravity_parameter_set(payload, path, label, model=model, tool=tool, arm=arm)
    return parse_yaml_parameter_set(payload, path, label)


def check_parameter_file(payload: bytes, path: str | os.PathLike, label: str) -> bool:
    """Validate a parameter file's bytes as :func:`load_parameter_set` would, without reducing a
    gravity file (that needs the variant): whether it is one.

    Raises:
        ParameterSetError: as :func:`load_parameter_set`, naming ``label``.
    """
    if saw_gc.looks_like_gravity_file(path, payload):
        saw_gc.parse_gravity_file(payload, label, path)
        return True
    parse_yaml_parameter_set(payload, path, label)
    return False
