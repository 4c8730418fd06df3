"""Where the packaged xacro sources live.

In a wheel the repository's ``urdf/`` folder is installed as ``psm_model/urdf``; in a source
checkout (or an editable install) it is found beside the package.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path

from psm_model.errors import DescriptionError

MAIN_XACRO = "psm.urdf.xacro"


def urdf_directory() -> Path:
    """Return the folder holding ``psm.urdf.xacro``, its includes and ``params/``.

    Raises:
        DescriptionError: if neither the installed nor the source-tree folder exists.
    """
    candidates = []
    try:
        candidates.append(Path(str(resources.files("psm_model") / "urdf")))
    except (ModuleNotFoundError, TypeError):  # pragma: no cover - odd importers
        pass
    candidates.append(Path(__file__).resolve().parents[2] / "urdf")
    for folder in candidates:
        if (folder / MAIN_XACRO).is_file():
            return folder
    raise DescriptionError(
        "cannot find the PSM xacro sources; looked in " + ", ".join(str(c) for c in candidates)
    )
