"""Inertial parameter sets: YAML files naming mass, centre of mass and inertia per link.

A set is chosen by name (a file ``<name>.yaml`` shipped in ``urdf/params/``) or by path. The
file format (units: kg, m, kg m^2; centre of mass in the link frame, inertia about the centre
of mass in link-frame axes)::

    name: my_set
    links:
      yaw_link:
        mass: 5.0
        com: [0.0, 0.0, 0.0]
        inertia: {ixx: 0.0025, iyy: 0.0025, izz: 0.00015, ixy: 0.0, ixz: 0.0, iyz: 0.0}
      ...   # one entry for each of PARAMETER_LINKS

Every set is validated before use: all links present and no unknown ones, positive finite
masses, finite centres of mass, and rotational inertias that are symmetric positive definite
and satisfy the triangle inequality (each principal moment at most the sum of the others).

A set may also carry an ``actuation:`` section (friction, rotor inertia, springs, offsets:
:class:`psm_model.actuation.ActuationModel`, validated there) and, when it was identified from
logs, an ``identification:`` section whose ``model`` names the variant it was identified for.
Sets without them behave as before (no actuation efforts).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from psm_model.actuation import ActuationModel
from psm_model.description.resources import urdf_directory
from psm_model.errors import InvalidChoiceError, InvalidValueError, ParameterSetError

#: The links a parameter set describes, in joint order (link i is moved by joint i).
PARAMETER_LINKS = (
    "yaw_link",
    "pitch_link",
    "insertion_link",
    "roll_link",
    "wrist_pitch_link",
    "wrist_yaw_link",
    "jaw_link",
)

_INERTIA_KEYS = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")


@dataclass(frozen=True)
class LinkInertial:
    """One link's inertial parameters.

    Attributes:
        mass: in [kg].
        com: centre of mass in the link frame, in [m], shape (3,).
        inertia: rotational inertia about the centre of mass, link-frame axes, [kg m^2], (3, 3).
    """

    mass: float
    com: np.ndarray
    inertia: np.ndarray


@dataclass(frozen=True)
class ParameterSet:
    """A validated parameter set.

    Attributes:
        name: the set's name (from the file, else the file stem).
        path: the YAML file it was read from.
        links: link name -> :class:`LinkInertial`.
        actuation: the actuation model, or None (the set has no ``actuation:`` section).
        identified_for: the variant (``"full"`` / ``"simplified"``) the set was identified
            for, or None.
    """

    name: str
    path: Path
    links: dict[str, LinkInertial]
    actuation: ActuationModel | None = None
    identified_for: str | None = None


def available_parameter_sets() -> list[str]:
    """Names of the parameter sets shipped with the package."""
    return sorted(p.stem for p in (urdf_directory() / "params").glob("*.yaml"))


def resolve_parameter_set(name_or_path: str | os.PathLike | None) -> Path:
    """Return the YAML file for a parameter set given by name or path.

    Args:
        name_or_path: a shipped set's name (e.g. ``"rbe501"``), a path to a YAML file, or None
            for the default ``rbe501``.

    Raises:
        InvalidChoiceError: a name that is neither a shipped set nor an existing file.
    """
    if name_or_path is None:
        name_or_path = "rbe501"
    text = os.fspath(name_or_path)
    shipped = urdf_directory() / "params" / f"{text}.yaml"
    if os.sep not in text and "/" not in text and not text.endswith((".yaml", ".yml")):
        if shipped.is_file():
            return shipped
        raise InvalidChoiceError(
            "parameter set", text, available_parameter_sets() + ["<path to a .yaml file>"]
        )
    path = Path(text).expanduser()
    if not path.is_file():
        raise ParameterSetError(f"{path}: parameter set file not found")
    return path.resolve()


def _number(path: Path, link: str, field: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = ""
        if isinstance(value, str):
            try:
                float(value)
                hint = " (YAML reads an exponent without a decimal point as text: write e.g. 1.0e-5, not 1e-5)"
            except ValueError:
                pass
        raise ParameterSetError(f"{path}: link {link!r}: {field} must be a number, got {value!r}{hint}")
    value = float(value)
    if not np.isfinite(value):
        raise ParameterSetError(f"{path}: link {link!r}: {field} must be finite, got {value!r}")
    return value


def _parse_link(path: Path, link: str, entry: object) -> LinkInertial:
    if not isinstance(entry, dict):
        raise ParameterSetError(f"{path}: link {link!r}: expected a mapping with mass, com, inertia")
    for key in ("mass", "com", "inertia"):
        if key not in entry:
            raise ParameterSetError(f"{path}: link {link!r}: missing {key!r}")
    unknown = sorted(set(entry) - {"mass", "com", "inertia"})
    if unknown:
        raise ParameterSetError(f"{path}: link {link!r}: unknown keys {unknown}; valid: mass, com, inertia")
    mass = _number(path, link, "mass", entry["mass"])
    if mass <= 0.0:
        raise ParameterSetError(f"{path}: link {link!r}: mass must be positive, got {mass!r}")
    com = entry["com"]
    if not isinstance(com, list) or len(com) != 3:
        raise ParameterSetError(f"{path}: link {link!r}: com must be a list of 3 numbers, got {com!r}")
    com = np.array([_number(path, link, f"com[{i}]", c) for i, c in enumerate(com)])
    inertia = entry["inertia"]
    if not isinstance(inertia, dict) or set(inertia) != set(_INERTIA_KEYS):
        raise ParameterSetError(
            f"{path}: link {link!r}: inertia must have exactly the keys {', '.join(_INERTIA_KEYS)}"
        )
    ixx, iyy, izz, ixy, ixz, iyz = (_number(path, link, f"inertia.{k}", inertia[k]) for k in _INERTIA_KEYS)
    matrix = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    moments = np.linalg.eigvalsh(matrix)
    if moments[0] <= 0.0:
        raise ParameterSetError(
            f"{path}: link {link!r}: inertia is not positive definite (principal moments {moments.tolist()})"
        )
    # Triangle inequality on the principal moments, with a relative slack for rounding.
    slack = 1e-9 * moments[-1]
    if moments[2] > moments[0] + moments[1] + slack:
        raise ParameterSetError(
            f"{path}: link {link!r}: inertia violates the triangle inequality "
            f"(principal moments {moments.tolist()}: the largest exceeds the sum of the others)"
        )
    return LinkInertial(mass=mass, com=com, inertia=matrix)


def load_parameter_set(name_or_path: str | os.PathLike | None = None) -> ParameterSet:
    """Read and validate a parameter set.

    Args:
        name_or_path: see :func:`resolve_parameter_set`.

    Raises:
        InvalidChoiceError: an unknown name.
        ParameterSetError: an unreadable file or one that fails validation; the message names
            the file and the link.
    """
    path = resolve_parameter_set(name_or_path)
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{path}:{mark.line + 1}:{mark.column + 1}" if mark else str(path)
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ParameterSetError(f"{where}: not valid YAML: {problem}") from None
    except OSError as exc:
        raise ParameterSetError(f"{path}: cannot read: {exc.strerror}") from None
    if not isinstance(data, dict) or not isinstance(data.get("links"), dict):
        raise ParameterSetError(f"{path}: expected a mapping with a 'links' mapping")
    links = data["links"]
    unknown = sorted(set(links) - set(PARAMETER_LINKS))
    if unknown:
        raise ParameterSetError(
            f"{path}: unknown link {unknown[0]!r}; valid links: {', '.join(PARAMETER_LINKS)}"
        )
    missing = [name for name in PARAMETER_LINKS if name not in links]
    if missing:
        raise ParameterSetError(f"{path}: missing link {missing[0]!r}; a set needs all of {', '.join(PARAMETER_LINKS)}")
    parsed = {name: _parse_link(path, name, links[name]) for name in PARAMETER_LINKS}
    actuation = None
    if data.get("actuation") is not None:
        try:
            actuation = ActuationModel.from_dict(data["actuation"], where="actuation")
        except InvalidValueError as exc:
            raise ParameterSetError(f"{path}: {exc}") from None
    identified_for = None
    provenance = data.get("identification")
    if provenance is not None:
        model = provenance.get("model") if isinstance(provenance, dict) else None
        if model not in ("full", "simplified"):
            raise ParameterSetError(f"{path}: identification.model must be 'full' or 'simplified', got {model!r}")
        identified_for = model
    return ParameterSet(name=str(data.get("name", path.stem)), path=path, links=parsed, actuation=actuation,
                        identified_for=identified_for)
