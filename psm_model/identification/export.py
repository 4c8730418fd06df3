"""Identified parameters as a parameter set (the YAML of ``urdf/params/``), and back.

A fitted theta becomes, per link, mass [kg], centre of mass [m, link frame] and rotational
inertia about the centre of mass [kg m^2, link-frame axes] (:func:`physical_parameters`), plus
the ``actuation:`` section (:meth:`psm_model.actuation.ActuationModel.to_dict`) and an
``identification:`` section recording the provenance: the variant and tool it was identified
for, gravity, the logs, the method and the solver status, and the metric tables.
"""

from __future__ import annotations

import datetime
import os
from pathlib import Path

import numpy as np
import yaml

from psm_model._files import write_text_atomically
from psm_model.description.params import PARAMETER_LINKS, parse_yaml_parameter_set
from psm_model.errors import PsmModelError
from psm_model.identification.estimate import IdentificationError
from psm_model.identification.regressor import (
    inertia_values,
    physical_parameters,
    pseudo_inertia,
)


def _round(value: float) -> float:
    return float(f"{value:.10g}")


def physical_links(theta: np.ndarray) -> dict:
    """The ``links:`` mapping of a parameter vector (70 inertial entries first).

    Raises:
        IdentificationError: a link that is not physical (mass <= 0 or a pseudo-inertia that is
            not positive definite); the message names it.
    """
    links = {}
    for index, link in enumerate(PARAMETER_LINKS):
        block = np.asarray(theta[10 * index:10 * index + 10], dtype=float)
        eigenvalues = np.linalg.eigvalsh(pseudo_inertia(block))
        if block[0] <= 0 or eigenvalues[0] <= 0:
            raise IdentificationError(f"link {link!r} is not physical (mass {block[0]:.4g} kg, pseudo-inertia "
                                      f"eigenvalues {np.array2string(eigenvalues, precision=3)}): fit with the "
                                      "consistent method")
        mass, com, inertia = physical_parameters(block)
        values = inertia_values(inertia)
        links[link] = {
            "mass": _round(mass),
            "com": [_round(c) for c in com],
            "inertia": {key: _round(values[i]) for i, key in
                        ((0, "ixx"), (2, "iyy"), (5, "izz"), (1, "ixy"), (3, "ixz"), (4, "iyz"))},
        }
    return links


def parameter_set_document(identification, name: str, validation=()) -> dict:
    """The YAML document (a dict) of an :class:`~psm_model.identification.fit.Identification`.

    Args:
        identification: the fit.
        name: the set's name.
        validation: metric tables on logs it was not fitted on.
    """
    estimate = identification.estimate
    settings = identification.settings
    actuation = identification.actuation.to_dict()
    for entries in (actuation["joints"], actuation["motors"]):
        for terms in entries.values():
            for key, value in terms.items():
                terms[key] = _round(value)
    return {
        "name": name,
        "source": f"identified by psm-identify ({estimate.method} fit) from {', '.join(identification.logs)}",
        "identification": {
            "model": settings["model"],
            "tool": settings["tool"],
            "gravity": [float(g) for g in settings["gravity"]],
            "logs": list(identification.logs),
            "method": estimate.method,
            "solver_status": estimate.status,
            "ridge": float(settings["ridge"]),
            "base_parameters": int(identification.base.rank),
            "smoothing_selection": settings.get("smoothing_selection"),
            "date": datetime.date.today().isoformat(),
            "metric": {
                "train": [_table(t) for t in identification.train],
                "validation": [_table(t) for t in validation],
            },
        },
        "links": physical_links(estimate.theta),
        "actuation": actuation,
    }


def _table(table) -> dict:
    data = table.to_dict()
    return {"log": data["log"], "metric": data["metric"], "samples": data["samples"],
            **{key: {row: round(value, 4) for row, value in data[key].items()}
               for key in ("relative", "window_relative", "rms")}}


HEADER = """\
# Parameter set {name!r}: identified from a real dVRK PSM's joint logs by psm-identify
# (see docs/identification.md). Units: mass kg; com m in the link frame; inertia kg m^2
# about the com, link-frame axes. The actuation section holds friction, rotor inertia,
# springs and offsets per joint and per wrist motor (psm_model.actuation).
# Identified for the {model!r} variant with tool {tool}: its link parameters load in every
# variant, but they reproduce the measured efforts with that one.
"""


def parameter_set_text(document: dict, path: str | os.PathLike = "<set>") -> str:
    """The YAML text of a parameter-set document (with a header comment), checked to load.

    Raises:
        IdentificationError: the text does not load as a parameter set.
    """
    text = HEADER.format(name=document["name"], model=document["identification"]["model"],
                         tool=document["identification"]["tool"])
    text += yaml.safe_dump(document, sort_keys=False, default_flow_style=None, width=110)
    try:
        parse_yaml_parameter_set(text.encode("utf-8"), path)
    except PsmModelError as exc:  # a set we write must load
        raise IdentificationError(f"{path}: the identified set does not load: {exc}") from None
    return text


def write_parameter_set(path: str | os.PathLike, document: dict) -> Path:
    """Write a parameter-set document atomically (see :func:`parameter_set_text`).

    Raises:
        IdentificationError: the set would not load (nothing is written).
    """
    path = Path(path)
    write_text_atomically(path, parameter_set_text(document, path))
    return path
