"""One run of xacro on the packaged sources: validated values in, URDF text out (no cache).

Nothing the caller gives is evaluated by xacro: the parameter set arrives as validated YAML
text and is written to a private copy, the instrument catalogue as an extract holding the one
entry rendered (the same numbers; xacro's YAML loader takes ~0.5 s on the whole catalogue), and
every run happens in a temporary folder whose path holds no ``$`` (xacro expands ``$(...)``
in the paths it is given).
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from psm_model._files import display_path
from psm_model.description import cache
from psm_model.description.instruments import CATALOGUE_FILE, catalogue_extract
from psm_model.description.resources import MAIN_XACRO, urdf_directory
from psm_model.errors import DescriptionError


def _temporary_base() -> str:
    configured = cache.configured_folder()
    bases = [b for b in (tempfile.gettempdir(), "/tmp", os.fspath(configured.parent) if configured else "")
             if b and "$" not in b and os.path.isdir(b)]
    if not bases:
        raise DescriptionError(f"the temporary folder {display_path(tempfile.gettempdir())!r} holds '$', which "
                               "xacro would expand: set TMPDIR to a folder without it")
    return bases[0]


def run_xacro(arguments: dict[str, str], params_yaml: str) -> str:
    """The URDF text xacro renders from the packaged sources.

    Args:
        arguments: the xacro ``name:=value`` arguments (``model``, ``tool``, ``arm``,
            ``prefix``); ``params`` and ``instruments`` are set here, to private copies.
        params_yaml: the validated parameter set as YAML (``ParameterSet.to_yaml`` and its
            friction section).

    Raises:
        DescriptionError: xacro failed (its first line), or no usable temporary folder.
    """
    import xacro  # heavy import, only when a render is needed

    source = urdf_directory() / MAIN_XACRO
    base = _temporary_base()
    cache.remove_short_lived_leftovers(base)
    with tempfile.TemporaryDirectory(prefix=cache.RENDER_PREFIX, dir=base) as folder:
        copy = Path(folder) / "params.yaml"
        copy.write_text(params_yaml, encoding="utf-8")
        extract = Path(folder) / CATALOGUE_FILE
        extract.write_text(catalogue_extract(arguments["tool"]), encoding="utf-8")
        mappings = {**arguments, "params": str(copy), "instruments": str(extract)}
        try:
            document = xacro.process_file(str(source), mappings=mappings)
        except Exception as exc:  # xacro raises many types; report them as one
            raise DescriptionError(f"{source}: xacro failed: {str(exc).splitlines()[0]}") from None
    return document.toprettyxml(indent="  ")
