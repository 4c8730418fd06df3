"""Render the PSM xacro to URDF, cached on disk by a hash of every input.

The cache folder is ``$PSM_MODEL_CACHE`` if set, else ``$XDG_CACHE_HOME/psm-model`` or
``~/.cache/psm-model``. A cache entry's name is the SHA-256 of the xacro sources, the parameter
file's bytes, the xacro arguments and the xacro version, so editing any of them renders anew.
Files are written to a temporary name in the same folder and renamed, so a reader never sees a
partial URDF.
"""

from __future__ import annotations

import hashlib
import logging
import os
import tempfile
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path

from psm_model.description.instruments import CATALOGUE_FILE, available_instruments, catalogue_extract, get_instrument
from psm_model.description.params import load_parameter_set
from psm_model.description.resources import MAIN_XACRO, urdf_directory
from psm_model._files import write_text_atomically as write_atomically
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
        self.args = (f"invalid prefix {prefix!r}: link and joint name prefixes cannot hold spaces or any of "
                     "< > & \" '",)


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
        if not isinstance(prefix, str) or any(c.isspace() or c in "<>&\"'" for c in prefix):
            raise _InvalidPrefixError(prefix)
        parameter_set = load_parameter_set(params)
        return cls(model=model, tool=tool, prefix=prefix, params=parameter_set.path, arm=arm)

    def mappings(self) -> dict[str, str]:
        """The xacro ``name:=value`` arguments."""
        return {
            "model": self.model,
            "tool": self.tool,
            "arm": self.arm,
            "prefix": self.prefix,
            "params": str(self.params) if self.params else "",
        }


def _cache_directory() -> Path:
    if os.environ.get("PSM_MODEL_CACHE"):
        return Path(os.environ["PSM_MODEL_CACHE"]).expanduser()
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "psm-model"


def _input_hash(variant: Variant) -> str:
    digest = hashlib.sha256()
    folder = urdf_directory()
    for source in sorted([*folder.glob("*.xacro"), folder / CATALOGUE_FILE]):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    if variant.params is not None:
        digest.update(Path(variant.params).read_bytes())
    for key, value in sorted(variant.mappings().items()):
        digest.update(f"{key}={value}\n".encode())
    try:
        digest.update(metadata.version("xacro").encode())
    except metadata.PackageNotFoundError:  # pragma: no cover
        pass
    return digest.hexdigest()


def _render(variant: Variant) -> str:
    import xacro  # heavy import, only when a render is needed

    source = urdf_directory() / MAIN_XACRO
    # The xacro's optional "instruments" argument: a catalogue holding only this variant's
    # entry (the same numbers; xacro's YAML loader takes ~0.5 s on the whole catalogue).
    with tempfile.TemporaryDirectory(prefix="psm-model-") as folder:
        extract = Path(folder) / CATALOGUE_FILE
        extract.write_text(catalogue_extract(variant.tool))
        try:
            document = xacro.process_file(str(source), mappings={**variant.mappings(), "instruments": str(extract)})
        except Exception as exc:  # xacro raises many types; report them as one
            raise DescriptionError(f"{source}: xacro failed: {str(exc).splitlines()[0]}") from None
    return document.toprettyxml(indent="  ")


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
        params: parameter-set name or YAML path (default ``rbe501``).
        arm: ``"classic"`` (default) or ``"si"``.

    Returns:
        A path inside the cache folder; treat the file as read-only.
    """
    variant = Variant.make(model, tool, prefix, params, arm)
    key = _input_hash(variant)
    arm_tag = "" if variant.arm == "classic" else f"_{variant.arm}"
    path = _cache_directory() / f"psm_{variant.model}_{variant.tool}{arm_tag}_{key[:20]}.urdf"
    if path.is_file():
        logger.debug("URDF cache hit: %s", path)
        return path
    logger.info("rendering %s (arm=%s, model=%s, tool=%s) to %s", MAIN_XACRO, variant.arm, variant.model, variant.tool,
                path)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_atomically(path, _render(variant))
    return path


def render_urdf(
    model: str = "full",
    tool: str | int = "400006",
    prefix: str = "",
    params: str | os.PathLike | None = None,
    arm: str = "classic",
) -> str:
    """Return the URDF text of a variant (through the cache); arguments as for :func:`urdf_path`."""
    return urdf_path(model, tool, prefix, params, arm).read_text()
