"""Render the PSM xacro to URDF, cached on disk by a hash of every input.

The cache folder is ``$PSM_MODEL_CACHE`` if set, else ``$XDG_CACHE_HOME/psm-model`` or
``~/.cache/psm-model`` (:mod:`psm_model.description.cache`: one that cannot be used is skipped
with a warning). A cache entry's name is the SHA-256 of the xacro sources, the validated
parameter set, the xacro arguments and the xacro version, so editing any of them renders anew.
Files are written to a temporary name in the same folder and renamed, so a reader never sees a
partial URDF. An entry's name ends with the SHA-256 of its content (``_<16 hex digits>.urdf``);
an entry that does not match it (truncated, edited) is logged, removed and rendered anew, never
used.

Nothing the caller gives is evaluated by xacro: the parameter file is read once and validated
(:func:`psm_model.description.parameter_files.load_parameter_set`), and xacro reads those validated
values from a private copy, never the caller's path (in which ``$(...)`` would be expanded);
the name prefix is put into the rendered URDF afterwards, verbatim (xacro would turn ``1e5``
into ``100000.0`` and ``true`` into ``True``).
"""

from __future__ import annotations

import hashlib
import logging
from importlib import metadata
from pathlib import Path
from xml.sax.saxutils import escape

from psm_model.description import cache
from psm_model.description.instruments import CATALOGUE_FILE
from psm_model.description.resources import MAIN_XACRO, urdf_directory
from psm_model.description.xacro_run import run_xacro
from psm_model.description.variant import ARMS, MODELS, PREFIX_TOKEN, TOOLS, Variant, as_variant  # noqa: F401
from psm_model.description.params import ParameterSet


logger = logging.getLogger(__name__)

#: Changes when the cache layout or the rendering changes (part of every cache key).
_CACHE_FORMAT = "2"

def _input_hash(variant: Variant) -> str:
    digest = hashlib.sha256(f"format={_CACHE_FORMAT}\n".encode())
    folder = urdf_directory()
    for source in sorted([*folder.glob("*.xacro"), folder / CATALOGUE_FILE]):
        digest.update(source.name.encode())
        digest.update(source.read_bytes())
    parameter_set = variant.resolved_parameter_set()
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
    set (:func:`~psm_model.description.xacro_run.run_xacro`), then the prefix put in verbatim."""
    parameter_set = variant.resolved_parameter_set()
    text = run_xacro(variant.mappings(), parameter_set.to_yaml() + _friction_yaml(parameter_set))
    if variant.prefix:
        text = text.replace(PREFIX_TOKEN, escape(variant.prefix, {'"': "&quot;"}))
    return text


def _content_digest(text: str) -> str:
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def _cached(folder: Path, stem: str) -> tuple[Path, str] | None:
    """The cache entry ``<stem>_<content hash>.urdf`` whose content matches the hash in its name,
    else None; an entry that does not (truncated, edited) is logged and removed."""
    if not folder.is_dir():
        return None
    try:
        candidates = sorted(folder.glob(f"{stem}_*.urdf"))
    except OSError:
        return None
    for candidate in candidates:
        recorded = candidate.stem[len(stem) + 1:]
        text = cache.read_entry(candidate)
        if text is None:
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
    folder = cache.cache_folder()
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
    return cache.store_entry(folder, path.name, text), text


def variant_urdf(variant: Variant) -> tuple[Path, str]:
    """The URDF of an already validated :class:`Variant`: its cache path and text (the
    parameter file is not read again)."""
    return _cached_urdf(variant)


def urdf_path(variant: Variant | str | None = None, **options) -> Path:
    """Return the path of the rendered URDF for a variant, rendering it if not cached.

    Args:
        variant: a :class:`Variant`, or a model name (``"full"``, ``"simplified"``) with the
            variant's other fields as keywords (``tool``, ``prefix``, ``params``, ``arm``), as
            for :func:`~psm_model.description.variant.as_variant`.

    Returns:
        A path inside the cache folder; treat the file as read-only.
    """
    return _cached_urdf(as_variant(variant, **options))[0]


def render_urdf(variant: Variant | str | None = None, **options) -> str:
    """Return the URDF text of a variant (through the cache); arguments as for :func:`urdf_path`."""
    return _cached_urdf(as_variant(variant, **options))[1]
