"""Render the PSM xacro to URDF, cached on disk by a hash of every input.

The cache folder is ``$PSM_MODEL_CACHE`` if set, else ``$XDG_CACHE_HOME/psm-model`` or
``~/.cache/psm-model``. A cache entry's name is the SHA-256 of the xacro sources, the validated
parameter set, the xacro arguments and the xacro version, so editing any of them renders anew.
Files are written to a temporary name in the same folder and renamed, so a reader never sees a
partial URDF. An entry's name ends with the SHA-256 of its content (``_<16 hex digits>.urdf``);
an entry that does not match it (truncated, edited) is logged, removed and rendered anew, never
used.

Nothing the caller gives is evaluated by xacro: the parameter file is read once and validated
(:func:`psm_model.description.params.load_parameter_set`), and xacro reads those validated
values from a private copy, never the caller's path (in which ``$(...)`` would be expanded);
the name prefix is put into the rendered URDF afterwards, verbatim (xacro would turn ``1e5``
into ``100000.0`` and ``true`` into ``True``).
"""

from __future__ import annotations

import hashlib
import logging
import os
import tempfile
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from xml.sax.saxutils import escape

from psm_model._files import display_path
from psm_model.description.instruments import CATALOGUE_FILE, available_instruments, catalogue_extract, get_instrument
from psm_model._files import write_text_atomically
from psm_model.description.params import ParameterSet, load_parameter_set
from psm_model.description.resources import MAIN_XACRO, urdf_directory
from psm_model.errors import DescriptionError, InvalidChoiceError

logger = logging.getLogger(__name__)

#: Model variants: the parallelogram as mimic joints, or the report's serial chain.
MODELS = ("full", "simplified")
#: Instruments: every part of the catalogue (``urdf/instruments.yaml``; default 400006, the
#: Large Needle Driver).
TOOLS = available_instruments()
#: Arms: the Classic PSM and the PSM Si (its insertion offset and joint limits).
ARMS = ("classic", "si")


class _InvalidPrefixError(InvalidChoiceError):
    """A link and joint name prefix with spaces or XML characters (an InvalidChoiceError whose
    message says "invalid", as there is no list of valid prefixes)."""

    def __init__(self, prefix: object):
        super().__init__("prefix", prefix, ["a string without spaces or XML characters"])
        self.args = (f"invalid prefix {display_path(repr(prefix))}: link and joint name prefixes cannot hold "
                     "spaces, control characters or any of < > & \" '",)


#: Rendered in place of a non-empty prefix, then replaced by it (xacro sees only this word).
_PREFIX_TOKEN = "PsmModelPrefixPlaceholderQx"
#: Changes when the cache layout or the rendering changes (part of every cache key).
_CACHE_FORMAT = "2"


@dataclass(frozen=True)
class Variant:
    """The xacro arguments that select one URDF.

    Attributes:
        model: ``"full"`` or ``"simplified"``.
        tool: a catalogued instrument part (:data:`TOOLS`), e.g. ``"400006"``.
        prefix: prepended to every link and joint name.
        params: path of the (validated) inertial parameter set.
        arm: ``"classic"`` or ``"si"``.
    """

    model: str = "full"
    tool: str = "400006"
    prefix: str = ""
    params: Path | None = None
    arm: str = "classic"
    parameter_set: ParameterSet | None = field(default=None, compare=False, repr=False)

    @classmethod
    def make(
        cls,
        model: str = "full",
        tool: str | int = "400006",
        prefix: str = "",
        params: str | os.PathLike | None = None,
        arm: str = "classic",
    ) -> "Variant":
        """Validate the arguments and resolve and validate the parameter set.

        Raises:
            InvalidChoiceError: an unknown model, tool, arm or parameter-set name.
            InvalidChoiceError: also a prefix with spaces or XML characters ("invalid prefix ...").
            ParameterSetError: a parameter file that is not physical.
        """
        if model not in MODELS:
            raise InvalidChoiceError("model", model, MODELS)
        tool = get_instrument(tool).part  # InvalidChoiceError listing the catalogue
        if arm not in ARMS:
            raise InvalidChoiceError("arm", arm, ARMS)
        if not isinstance(prefix, str) or not prefix.isprintable() or any(
                c.isspace() or c in "<>&\"'" for c in prefix) or _PREFIX_TOKEN in prefix or len(prefix) > 200:
            raise _InvalidPrefixError(prefix)
        parameter_set = load_parameter_set(params)
        return cls(model=model, tool=tool, prefix=prefix, params=parameter_set.path, arm=arm,
                   parameter_set=parameter_set)

    def mappings(self, params_copy: str | os.PathLike | None = None) -> dict[str, str]:
        """The xacro ``name:=value`` arguments (the prefix as a placeholder word, see the module
        docstring; ``params`` the private copy of the validated set, when given)."""
        return {
            "model": self.model,
            "tool": self.tool,
            "arm": self.arm,
            "prefix": _PREFIX_TOKEN if self.prefix else "",
            "params": os.fspath(params_copy) if params_copy is not None else "",
        }


def _cache_directory() -> Path:
    if os.environ.get("PSM_MODEL_CACHE"):
        return Path(os.environ["PSM_MODEL_CACHE"]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "psm-model"


def _parameter_set(variant: Variant) -> ParameterSet:
    return variant.parameter_set if variant.parameter_set is not None else load_parameter_set(variant.params)


def _input_hash(variant: Variant) -> str:
    digest = hashlib.sha256(f"format={_CACHE_FORMAT}\n".encode())
    folder = urdf_directory()
    for source in sorted([*folder.glob("*.xacro"), folder / CATALOGUE_FILE]):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    parameter_set = _parameter_set(variant)
    digest.update(parameter_set.digest.encode())  # the file's bytes, as read once
    digest.update(parameter_set.to_yaml().encode())
    digest.update(_friction_yaml(parameter_set).encode())
    for key, value in sorted({"model": variant.model, "tool": variant.tool, "arm": variant.arm,
                              "prefix": variant.prefix}.items()):
        digest.update(f"{key}={value}\n".encode())
    try:
        digest.update(metadata.version("xacro").encode())
    except metadata.PackageNotFoundError:  # pragma: no cover
        pass
    return digest.hexdigest()


def _friction_yaml(parameter_set: ParameterSet) -> str:
    """The joint-side viscous and Coulomb terms of the set's actuation (joints with either
    non-zero) as an ``actuation: joints:`` YAML section for the xacro's ``<dynamics>``, or ''."""
    actuation = parameter_set.actuation
    if actuation is None:
        return ""
    from psm_model.description.params import _yaml_float

    lines = []
    for joint in actuation.joint_names:
        viscous = float(actuation.coefficients.get(f"joint.{joint}.viscous", 0.0))
        coulomb = float(actuation.coefficients.get(f"joint.{joint}.coulomb", 0.0))
        if viscous != 0.0 or coulomb != 0.0:
            lines.append(f"    {joint}: {{viscous: {_yaml_float(viscous)}, coulomb: {_yaml_float(coulomb)}}}")
    return "actuation:\n  joints:\n" + "\n".join(lines) + "\n" if lines else ""


def _render(variant: Variant) -> str:
    """The URDF text of ``variant``: xacro on the packaged sources with the validated parameter
    set (a private copy), then the prefix put in verbatim."""
    import xacro  # heavy import, only when a render is needed

    source = urdf_directory() / MAIN_XACRO
    # xacro expands $(...) in the path it is given: use a temporary folder whose path has no '$'.
    bases = [b for b in (tempfile.gettempdir(), "/tmp", os.fspath(_cache_directory().parent))
             if "$" not in b and os.path.isdir(b)]
    if not bases:
        raise DescriptionError(f"the temporary folder {display_path(tempfile.gettempdir())!r} holds '$', which "
                               "xacro would expand: set TMPDIR to a folder without it")
    with tempfile.TemporaryDirectory(prefix="psm-model-", dir=bases[0]) as folder:
        copy = Path(folder) / "params.yaml"
        parameter_set = _parameter_set(variant)
        copy.write_text(parameter_set.to_yaml() + _friction_yaml(parameter_set), encoding="utf-8")
        # The xacro's optional "instruments" argument: a catalogue holding only this variant's
        # entry (the same numbers; xacro's YAML loader takes ~0.5 s on the whole catalogue).
        extract = Path(folder) / CATALOGUE_FILE
        extract.write_text(catalogue_extract(variant.tool), encoding="utf-8")
        try:
            document = xacro.process_file(str(source), mappings={**variant.mappings(copy), "instruments": str(extract)})
        except Exception as exc:  # xacro raises many types; report them as one
            raise DescriptionError(f"{source}: xacro failed: {str(exc).splitlines()[0]}") from None
    text = document.toprettyxml(indent="  ")
    if variant.prefix:
        text = text.replace(_PREFIX_TOKEN, escape(variant.prefix, {'"': "&quot;"}))
    return text


def _content_digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _cached(folder: Path, stem: str) -> tuple[Path, str] | None:
    """The cache entry ``<stem>_<content hash>.urdf`` whose content matches the hash in its name,
    else None; an entry that does not (truncated, edited) is logged and removed."""
    if not folder.is_dir():
        return None
    for candidate in sorted(folder.glob(f"{stem}_*.urdf")):
        recorded = candidate.stem[len(stem) + 1:]
        try:
            text = candidate.read_bytes().decode("utf-8")
        except (OSError, UnicodeDecodeError) as exc:
            logger.warning("URDF cache entry %s is unreadable (%s); rendering it anew", candidate, exc)
            continue
        if _content_digest(text) == recorded:
            return candidate, text
        logger.warning("URDF cache entry %s does not match the content hash in its name (damaged or edited); "
                       "rendering it anew", candidate)
        try:
            candidate.unlink()
        except OSError:
            pass
    return None


def _cached_urdf(variant: Variant) -> tuple[Path, str]:
    """The cache entry of ``variant`` and its text, rendering it when missing or damaged."""
    key = _input_hash(variant)
    folder = _cache_directory()
    arm_tag = "" if variant.arm == "classic" else f"_{variant.arm}"
    stem = f"psm_{variant.model}_{variant.tool}{arm_tag}_{key[:20]}"
    hit = _cached(folder, stem)
    if hit is not None:
        logger.debug("URDF cache hit: %s", hit[0])
        return hit
    text = _render(variant)
    path = folder / f"{stem}_{_content_digest(text)}.urdf"
    logger.info("rendered %s (arm=%s, model=%s, tool=%s) to %s", MAIN_XACRO, variant.arm, variant.model,
                variant.tool, path)
    folder.mkdir(parents=True, exist_ok=True)
    write_text_atomically(path, text)
    return path, text


def variant_urdf(variant: Variant) -> tuple[Path, str]:
    """The URDF of an already validated :class:`Variant`: its cache path and text (the
    parameter file is not read again)."""
    return _cached_urdf(variant)


def urdf_path(
    model: str = "full",
    tool: str | int = "400006",
    prefix: str = "",
    params: str | os.PathLike | None = None,
    arm: str = "classic",
) -> Path:
    """Return the path of the rendered URDF for a variant, rendering it if not cached.

    Args:
        model: ``"full"`` or ``"simplified"``.
        tool: a catalogued instrument part (:data:`TOOLS`, default ``"400006"``).
        prefix: prepended to every link and joint name.
        params: parameter-set name or YAML path (default
            :data:`psm_model.constants.DEFAULT_PARAMETER_SET`).
        arm: ``"classic"`` (default) or ``"si"``.

    Returns:
        A path inside the cache folder; treat the file as read-only.
    """
    return _cached_urdf(Variant.make(model, tool, prefix, params, arm))[0]


def render_urdf(
    model: str = "full",
    tool: str | int = "400006",
    prefix: str = "",
    params: str | os.PathLike | None = None,
    arm: str = "classic",
) -> str:
    """Return the URDF text of a variant (through the cache); arguments as for :func:`urdf_path`."""
    return _cached_urdf(Variant.make(model, tool, prefix, params, arm))[1]
