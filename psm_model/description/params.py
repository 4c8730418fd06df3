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

The file is read once (at most :data:`MAX_PARAMS_BYTES`, UTF-8) and parsed with bounds
checked while the document is composed, before anything is built from it, so that no file can
make the parser work without end: at most :data:`MAX_YAML_NODES` nodes, an alias (``*a``)
counting as all the nodes it repeats (so a "billion laughs" document of nested aliases is
refused at once), nested at most :data:`MAX_YAML_DEPTH` deep, scalars of at most
:data:`MAX_YAML_SCALAR` characters, mapping keys that are text and unique. Errors name the
file and, where there is one, the line and column.
"""

from __future__ import annotations

import hashlib
import os
import re
import unicodedata
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from psm_model._files import display_path, escape_text, read_input_bytes, shorten
from psm_model.actuation import ActuationModel
from psm_model.constants import MAX_LINK_LENGTH, MAX_LINK_MASS
from psm_model.description.resources import urdf_directory
from psm_model.errors import InvalidChoiceError, InvalidValueError, ParameterSetError, PsmModelError

#: Largest parameter-set file read [bytes] (a set is about 2 kB).
MAX_PARAMS_BYTES = 1024 * 1024
#: The most YAML nodes (mappings, lists, scalars) in a parameter set (a set has about 150).
MAX_YAML_NODES = 10_000
#: The deepest nesting of YAML mappings and lists (a set needs 4).
MAX_YAML_DEPTH = 16
#: The longest YAML scalar [characters].
MAX_YAML_SCALAR = 1_000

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
#: The full model's parallelogram bodies, which share ``pitch_link``'s parameters (the xacro's
#: rule: each carries a fixed fraction of its mass, its centre of mass where ``pitch_link``'s is);
#: the Classic's five bars, then the PSM Si's three (``model:=full arm:=si``).
PARALLELOGRAM_BODIES = ("back_bar_link", "front_bar_link", "bottom_bar_link", "top_bar_link", "carrier_link",
                        "pitch1_bar_link", "pitch2_bar_link", "pitch3_bar_link")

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
    actuation: ActuationModel | None = field(default=None, compare=False)
    identified_for: str | None = None
    digest: str = field(default="", compare=False)

    def to_yaml(self) -> str:
        """The validated set as YAML text that any YAML 1.1 reader (xacro's) reads back exactly:
        every number written with a decimal point and a signed exponent, keys in a fixed order."""
        lines = [f"name: {_yaml_string(self.name)}", "links:"]
        for link, entry in self.links.items():
            lines.append(f"  {link}:")
            lines.append(f"    mass: {_yaml_float(entry.mass)}")
            lines.append(f"    com: [{', '.join(_yaml_float(c) for c in entry.com)}]")
            matrix = entry.inertia
            values = {"ixx": matrix[0, 0], "iyy": matrix[1, 1], "izz": matrix[2, 2],
                      "ixy": matrix[0, 1], "ixz": matrix[0, 2], "iyz": matrix[1, 2]}
            lines.append("    inertia: {" + ", ".join(f"{k}: {_yaml_float(values[k])}" for k in _INERTIA_KEYS) + "}")
        return "\n".join(lines) + "\n"


def _yaml_float(value: float) -> str:
    """``value`` as a YAML 1.1 float: ``5.0``, ``1.0e-5``, ``1.0e+300`` (a bare ``1e300`` is text)."""
    text = repr(float(value))
    if "e" in text:
        mantissa, exponent = text.split("e")
        if "." not in mantissa:
            mantissa += ".0"
        sign = "-" if exponent.startswith("-") else "+"
        return f"{mantissa}e{sign}{exponent.lstrip('+-').lstrip('0') or '0'}"
    return text if "." in text else text + ".0"


def _show(value: object, limit: int = 60) -> str:
    """``repr(value)`` for a message: escaped, and cut when long."""
    text = repr(value)
    return escape_text(text if len(text) <= limit else text[:limit] + f"... ({len(text):,} characters)")


def _yaml_string(text: str) -> str:
    """``text`` as a double-quoted YAML string."""
    import json

    return json.dumps(text, ensure_ascii=True)


class _Mapping(dict):
    """A YAML mapping that remembers where each value starts (``marks[key]``)."""

    marks: dict


class _Sequence(list):
    """A YAML list that remembers where each item starts (``marks[i]``)."""

    marks: list


#: Plain scalars PyYAML (YAML 1.1) reads as numbers other than the decimal they show: base 60
#: (``1:30`` is 90), octal (``010`` is 8), hexadecimal, binary, and digits grouped with ``_``.
_YAML11_NUMBER = re.compile(r"^[-+]?(?:[0-9][0-9_]*(?::[0-5]?[0-9])+(?:\.[0-9_]*)?|0[0-7_]+|0x[0-9a-fA-F_]+|0b[01_]+"
                            r"|[0-9][0-9]*_[0-9_]*(?:\.[0-9_]*)?(?:[eE][-+][0-9]+)?|[0-9]*\.[0-9]*_[0-9_]*)$")


class _BoundedLoader(yaml.SafeLoader):
    """PyYAML's safe loader with the bounds of the module docstring checked as each node is
    composed (before any object is built) and mappings that keep the places of their values."""

    def __init__(self, stream, label: str):
        super().__init__(stream)
        self.label = label
        self.nodes = 0
        self.depth = 0
        self.sizes: dict[str, int] = {}

    def _refuse(self, mark, message: str) -> ParameterSetError:
        where = f"{self.label}:{mark.line + 1}:{mark.column + 1}" if mark is not None else self.label
        return ParameterSetError(f"{where}: {message}")

    def _count(self, mark, count: int) -> None:
        self.nodes += count
        if self.nodes > MAX_YAML_NODES:
            raise self._refuse(mark, f"more than {MAX_YAML_NODES:,} YAML nodes (aliases counted as the nodes "
                                     "they repeat), the limit for a parameter set")

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            # An alias repeats its anchor's nodes: count them, so that nested aliases (a "billion
            # laughs" document) are refused long before anything is built from them.
            self._count(event.start_mark, self.sizes.get(event.anchor, 1))
            return super().compose_node(parent, index)
        before = self.nodes
        self._count(event.start_mark, 1)
        if isinstance(event, yaml.ScalarEvent) and len(event.value) > MAX_YAML_SCALAR:
            raise self._refuse(event.start_mark, f"a value of {len(event.value):,} characters, more than "
                                                 f"{MAX_YAML_SCALAR:,}: {shorten(event.value, 30)}")
        if isinstance(event, yaml.ScalarEvent) and event.style is None and _YAML11_NUMBER.match(event.value):
            raise self._refuse(event.start_mark, f"{shorten(event.value, 30)} is a YAML 1.1 number (base 60, 8, 16 "
                                                 "or 2, or with '_'), read as another value than it shows: write "
                                                 "the plain decimal number")
        nested = isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent))
        if nested:
            self.depth += 1
            if self.depth > MAX_YAML_DEPTH:
                raise self._refuse(event.start_mark, f"YAML nested more than {MAX_YAML_DEPTH} levels deep")
        try:
            node = super().compose_node(parent, index)
        finally:
            if nested:
                self.depth -= 1
        anchor = getattr(event, "anchor", None)
        if anchor is not None:
            self.sizes[anchor] = self.nodes - before
        return node

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            self.flatten_mapping(node)
            seen = set()
            for key_node, _ in node.value:
                key = self.construct_object(key_node, deep=deep)
                if not isinstance(key, str):
                    raise self._refuse(key_node.start_mark, f"a key must be text, got {type(key).__name__} "
                                                            f"{shorten(str(key_node.value), 30)}")
                if key in seen:
                    raise self._refuse(key_node.start_mark, f"duplicate key {shorten(key, 40)}")
                seen.add(key)
        return super().construct_mapping(node, deep=deep)


def _construct_map(loader: _BoundedLoader, node):
    data = _Mapping()
    data.marks = {}
    yield data
    data.update(loader.construct_mapping(node))
    data.marks = {key_node.value: value_node.start_mark for key_node, value_node in node.value}


def _construct_sequence(loader: _BoundedLoader, node):
    data = _Sequence()
    data.marks = []
    yield data
    data.extend(loader.construct_sequence(node))
    data.marks = [item.start_mark for item in node.value]


_BoundedLoader.add_constructor("tag:yaml.org,2002:map", _construct_map)
_BoundedLoader.add_constructor("tag:yaml.org,2002:seq", _construct_sequence)


#: The keys a parameter set may have at its top level, and in its ``identification:`` provenance.
TOP_LEVEL_KEYS = ("name", "source", "links", "actuation", "identification")
IDENTIFICATION_KEYS = ("model", "tool", "gravity", "mounting_pitch", "logs", "method", "solver_status", "ridge",
                       "base_parameters", "smoothing_selection", "date", "metric", "refit", "pipeline", "base_set")


def _refuse_unknown_keys(label: str, mapping: dict, known, what: str) -> None:
    """A key not in ``known`` is refused naming its line and column, with the closest known key."""
    import difflib

    for key in mapping:
        if key not in known:
            close = difflib.get_close_matches(str(key), known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ParameterSetError(f"{_where(label, mapping, key)}: unknown {what} {shorten(str(key), 40)}{hint}; "
                                    f"valid: {', '.join(known)}")


def _where(label: str, container: object, key) -> str:
    """``file:line:col`` of ``container[key]`` when known, else the file."""
    marks = getattr(container, "marks", None)
    try:
        mark = marks[key] if marks is not None else None
    except (KeyError, IndexError, TypeError):
        mark = None
    return f"{label}:{mark.line + 1}:{mark.column + 1}" if mark is not None else label


#: Characters a YAML file may not hold (C0 controls but tab and newlines, DEL, the non-characters).
_CONTROL_CHARACTER = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f\ufffe\uffff]")


def parse_parameter_yaml(payload: bytes, label: str) -> object:
    """Parse a parameter set's bytes under the bounds of the module docstring.

    Args:
        payload: the file's bytes (UTF-8, a leading byte-order mark allowed).
        label: the file as named in messages.

    Raises:
        ParameterSetError: not UTF-8, not valid YAML, or past a bound; naming ``label:line:col``.
    """
    if payload.startswith(b"\xef\xbb\xbf"):
        payload = payload[3:]
    try:
        text = payload.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = payload.count(b"\n", 0, exc.start) + 1
        column = exc.start - (payload.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ParameterSetError(f"{label}:{line}:{column}: not UTF-8 text (byte 0x{payload[exc.start]:02x})") from None
    control = _CONTROL_CHARACTER.search(text)  # YAML's reader refuses these: say where, in one line
    if control is not None:
        index = control.start()
        line = text.count("\n", 0, index) + 1
        column = index - (text.rfind("\n", 0, index) + 1) + 1
        raise ParameterSetError(f"{label}:{line}:{column}: a control character (U+{ord(control.group()):04X}) is "
                                "not allowed in a parameter file")
    loader = _BoundedLoader(text, label)
    try:
        return loader.get_single_data()
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f"{label}:{mark.line + 1}:{mark.column + 1}" if mark else label
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ParameterSetError(f"{where}: not valid YAML: {problem}") from None
    except RecursionError:
        raise ParameterSetError(f"{label}: YAML nested too deeply") from None
    finally:
        loader.dispose()


def available_parameter_sets() -> list[str]:
    """Names of the parameter sets shipped with the package."""
    return sorted(p.stem for p in (urdf_directory() / "params").glob("*.yaml"))


def resolve_parameter_set(name_or_path: str | os.PathLike | None) -> Path:
    """Return the YAML file for a parameter set given by name or path.

    Args:
        name_or_path: a shipped set's name (e.g. ``"rbe501"``), a path to a YAML file, or None
            for the default :data:`psm_model.constants.DEFAULT_PARAMETER_SET`.

    Raises:
        InvalidChoiceError: a name that is neither a shipped set nor an existing file.
    """
    if name_or_path is None:
        from psm_model.constants import DEFAULT_PARAMETER_SET

        name_or_path = DEFAULT_PARAMETER_SET
    if not isinstance(name_or_path, (str, os.PathLike)):
        raise ParameterSetError(f"params must be a parameter-set name or the path of a YAML file (a str or a "
                                f"path), got {type(name_or_path).__name__} {_show(name_or_path)}")
    text = os.fspath(name_or_path)
    if not isinstance(text, str):
        raise ParameterSetError(f"params must be a parameter-set name or the path of a YAML file as text, got a "
                                f"bytes path {_show(text)}: decode it first")
    if not text or "\x00" in text:
        raise ParameterSetError(f"params must name a parameter set or a YAML file, got {shorten(text, 40)}")
    shipped = urdf_directory() / "params" / f"{text}.yaml"
    if os.sep not in text and "/" not in text and not text.endswith((".yaml", ".yml", ".json")):
        if shipped.is_file():
            return shipped
        raise InvalidChoiceError(
            "parameter set", text, available_parameter_sets() + ["<path to a .yaml file or a controller .json gravity file>"]
        )
    path = Path(text).expanduser()
    if not os.path.lexists(path):
        raise ParameterSetError(f"{display_path(path)}: parameter set file not found")
    # A regular file by its real path; anything else (a pipe such as /dev/fd/63) as given, for
    # load_parameter_set to read or refuse.
    return Path(os.path.realpath(path)) if os.path.isfile(path) else path


def _number(where: str, link: str, field: str, value: object) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        hint = ""
        if isinstance(value, str):
            try:
                number = float(value)
            except (ValueError, OverflowError):
                number = None
            if number is not None and np.isfinite(number):
                hint = (" (YAML reads a number with an exponent as text unless it has a decimal point and a "
                        f"signed exponent: write e.g. {_yaml_float(number)})")
        shown = shorten(value, 40) if isinstance(value, str) else _show(value)
        raise ParameterSetError(f"{where}: link {link!r}: {field} must be a number, got {shown}{hint}")
    try:
        number = float(value)
    except OverflowError:
        raise ParameterSetError(f"{where}: link {link!r}: {field} is too large ({len(str(abs(value)))} digits)") from None
    if not np.isfinite(number):
        raise ParameterSetError(f"{where}: link {link!r}: {field} must be finite, got {number!r}")
    return number


def _parse_link(label: str, link: str, entry: object, where: str) -> LinkInertial:
    if not isinstance(entry, dict):
        raise ParameterSetError(f"{where}: link {link!r}: expected a mapping with mass, com, inertia")
    for key in ("mass", "com", "inertia"):
        if key not in entry:
            raise ParameterSetError(f"{where}: link {link!r}: missing {key!r}")
    unknown = sorted(str(k) for k in set(entry) - {"mass", "com", "inertia"})
    if unknown:
        shown = ", ".join(shorten(u, 40) for u in unknown[:3]) + (f" (and {len(unknown) - 3} more)" if len(unknown) > 3 else "")
        raise ParameterSetError(f"{_where(label, entry, unknown[0])}: link {link!r}: unknown keys "
                                f"{shown}; valid: mass, com, inertia")
    mass = _number(_where(label, entry, "mass"), link, "mass", entry["mass"])
    if mass <= 0.0:
        raise ParameterSetError(f"{_where(label, entry, 'mass')}: link {link!r}: mass must be positive, got {mass!r}")
    if mass > MAX_LINK_MASS:
        raise ParameterSetError(f"{_where(label, entry, 'mass')}: link {link!r}: mass {mass:g} kg is more than "
                                f"{MAX_LINK_MASS:g} kg (a mass in grams?)")
    com = entry["com"]
    if not isinstance(com, list) or len(com) != 3:
        shown = f"{len(com)} items" if isinstance(com, list) else _show(com)
        raise ParameterSetError(f"{_where(label, entry, 'com')}: link {link!r}: com must be a list of 3 numbers, "
                                f"got {shown}")
    com = np.array([_number(_where(label, com, i), link, f"com[{i}]", c) for i, c in enumerate(com)])
    far = int(np.argmax(np.abs(com)))
    if abs(com[far]) > MAX_LINK_LENGTH:
        raise ParameterSetError(f"{_where(label, entry['com'], far)}: link {link!r}: com[{far}] = {com[far]:g} m is "
                                f"farther than {MAX_LINK_LENGTH:g} m from the link frame (millimetres?)")
    inertia = entry["inertia"]
    if not isinstance(inertia, dict) or set(inertia) != set(_INERTIA_KEYS):
        raise ParameterSetError(
            f"{_where(label, entry, 'inertia')}: link {link!r}: inertia must have exactly the keys "
            f"{', '.join(_INERTIA_KEYS)}"
        )
    path = _where(label, entry, "inertia")
    ixx, iyy, izz, ixy, ixz, iyz = (_number(_where(label, inertia, k), link, f"inertia.{k}", inertia[k])
                                    for k in _INERTIA_KEYS)
    matrix = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    moments = np.linalg.eigvalsh(matrix)
    if moments[-1] > MAX_LINK_MASS * MAX_LINK_LENGTH ** 2:
        raise ParameterSetError(f"{path}: link {link!r}: a principal moment of {moments[-1]:g} kg m^2 is more than "
                                f"{MAX_LINK_MASS * MAX_LINK_LENGTH ** 2:g} kg m^2 ({MAX_LINK_MASS:g} kg at "
                                f"{MAX_LINK_LENGTH:g} m: units?)")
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


def load_yaml_parameter_set(name_or_path: str | os.PathLike | None = None) -> ParameterSet:
    """Read and validate a YAML parameter set (a shipped name or a file).

    A dVRK controller gravity file is not read here: it becomes a set only for a variant
    (:func:`psm_model.description.parameter_files.load_parameter_set` reads either).

    Raises:
        InvalidChoiceError: an unknown name.
        ParameterSetError: an unreadable file or one that fails validation; the message names
            the file and the link.
    """
    path, payload, label = read_parameter_file(name_or_path)
    return parse_yaml_parameter_set(payload, path, label)


def read_parameter_file(name_or_path: str | os.PathLike | None) -> tuple[Path, bytes, str]:
    """The file a parameter-set name or path resolves to, its bytes (at most
    :data:`MAX_PARAMS_BYTES`) and its label for messages.

    Raises:
        InvalidChoiceError: an unknown name.
        ParameterSetError: a file that cannot be read under the input policy.
    """
    path = resolve_parameter_set(name_or_path)
    try:
        payload, label = read_input_bytes(path, "a parameter set", MAX_PARAMS_BYTES)
    except PsmModelError as exc:
        raise ParameterSetError(str(exc)) from None
    return path, payload, label


def parse_yaml_parameter_set(payload: bytes, path: str | os.PathLike, label: str | None = None) -> ParameterSet:
    """Validate a YAML parameter set from the bytes of its file (see :func:`load_yaml_parameter_set`).

    Args:
        payload: the YAML file's bytes.
        path: the file they were read from (recorded in the result).
        label: the file as named in messages (default: ``path``, escaped).
    """
    path = Path(path)
    label = display_path(path) if label is None else label
    data = parse_parameter_yaml(payload, label)
    if not isinstance(data, dict):
        raise ParameterSetError(f"{label}: expected a mapping with a 'links' mapping")
    _refuse_unknown_keys(label, data, TOP_LEVEL_KEYS, "top-level key")
    if not isinstance(data.get("links"), dict):
        raise ParameterSetError(f"{label}: expected a mapping with a 'links' mapping")
    if isinstance(data.get("identification"), dict):
        _refuse_unknown_keys(label, data["identification"], IDENTIFICATION_KEYS, "identification key")
    links = data["links"]
    unknown = [name for name in links if name not in PARAMETER_LINKS]
    if unknown:
        raise ParameterSetError(
            f"{_where(label, links, unknown[0])}: unknown link {shorten(unknown[0], 40)}; valid links: "
            f"{', '.join(PARAMETER_LINKS)}"
        )
    missing = [name for name in PARAMETER_LINKS if name not in links]
    if missing:
        raise ParameterSetError(f"{_where(label, data, 'links')}: missing link {missing[0]!r}; a set needs all of "
                                f"{', '.join(PARAMETER_LINKS)}")
    parsed = {name: _parse_link(label, name, links[name], _where(label, links, name)) for name in PARAMETER_LINKS}
    name = data.get("name", path.stem)
    if not isinstance(name, (str, int, float)) or isinstance(name, bool):
        raise ParameterSetError(f"{_where(label, data, 'name')}: name must be text, got {type(name).__name__}")
    if any(unicodedata.category(c) in ("Cc", "Cf") for c in str(name)):  # YAML escapes ("\e") make them
        raise ParameterSetError(f"{_where(label, data, 'name')}: name holds a control character: "
                                f"{escape_text(shorten(str(name), 40))}")
    actuation = None
    if data.get("actuation") is not None:
        try:
            actuation = ActuationModel.from_dict(data["actuation"], where="actuation")
        except InvalidValueError as exc:
            raise ParameterSetError(f"{_where(label, data, 'actuation')}: {exc}") from None
    identified_for = None
    provenance = data.get("identification")
    if provenance is not None:
        recorded = provenance.get("model") if isinstance(provenance, dict) else None
        if recorded not in ("full", "simplified"):
            raise ParameterSetError(f"{_where(label, data, 'identification')}: identification.model must be 'full' "
                                    f"or 'simplified', got {shorten(repr(recorded), 40)}")
        identified_for = recorded
    return ParameterSet(name=str(name), path=path, links=parsed, actuation=actuation, identified_for=identified_for,
                        digest=hashlib.sha256(payload).hexdigest())
