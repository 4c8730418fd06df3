"""The models psm-view shows: psm-model's URDF with the dVRK meshes, or another PSM URDF (the
official dVRK one) whose joints are matched to psm-model's by name.

A joints CSV holds psm-model's joints (:data:`psm_model.constants.PSM_JOINTS`: yaw, pitch, insertion,
roll, wrist_pitch, wrist_yaw, jaw). Another URDF's actuated joints are matched to them after
removing the URDF's prefix (found from its ``<prefix>tool_tip_link``) and the ``outer_`` that
older dvrk_model URDFs put before the arm and wrist joints (``PSM1_outer_yaw`` is ``yaw``).
Units are the URDF's (rad, m), as in the CSV.
"""

from __future__ import annotations

import logging
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

from psm_model.constants import PSM_JOINTS, TIP_FRAME
from psm_model.description.meshes import (
    ENV_VARIABLE,
    PACKAGE_URI,
    MeshSource,
    apply_meshes,
    localize_package_uris,
    locate_meshes,
)
from psm_model.description.official import load_urdf_text_for_pinocchio
from psm_model.errors import DescriptionError
from psm_model.backends.pinocchio import PsmModel

logger = logging.getLogger(__name__)

#: Joint-name spellings of other PSM URDFs (prefix removed) -> psm-model's names.
JOINT_ALIASES = {f"outer_{name}": name for name in PSM_JOINTS}


def with_dvrk_meshes(psm: PsmModel, source: MeshSource) -> PsmModel:
    """psm-model's model with the dVRK mesh visuals and the two jaw halves (same dynamics).

    Args:
        psm: a packaged PSM (from :func:`psm_model.load_model`).
        source: where the meshes are (a local folder).
    """
    tool = psm.variant.tool if psm.variant is not None else None
    arm = getattr(psm.variant, "arm", None)
    meshed = apply_meshes(psm.urdf_text, source, prefix=psm.prefix, document=psm.source, tool=tool, arm=arm)
    return PsmModel(meshed.text, source=f"{psm.source} (dVRK meshes)", variant=psm.variant, gravity=psm.gravity,
                    prefix=psm.prefix)


def urdf_prefix(urdf_text: str) -> str:
    """The prefix of a PSM URDF's names: what precedes ``tool_tip_link`` (empty when no link
    ends so)."""
    try:
        root = ET.fromstring(urdf_text)
    except ET.ParseError:
        return ""
    for link in root.iter("link"):
        name = link.get("name", "")
        if name.endswith(TIP_FRAME):
            return name[: -len(TIP_FRAME)]
    return ""


def load_other_urdf(path: str | os.PathLike, source: MeshSource | None = None) -> PsmModel:
    """Load another PSM URDF (e.g. the official dVRK one) for the viewer.

    Args:
        path: the URDF file.
        source: where its ``package://dvrk_model/meshes/...`` meshes are; None: found as
            :func:`~psm_model.description.meshes.locate_meshes` finds them when the URDF names
            such meshes (``$DVRK_MODEL_MESHES``, the ROS paths).

    Raises:
        DescriptionError: the file is not a loadable URDF.
    """
    path = Path(path)
    text = load_urdf_text_for_pinocchio(path)
    if source is None and PACKAGE_URI in text:
        try:
            source = locate_meshes(None)
        except DescriptionError:
            raise DescriptionError(f"{path} names its meshes {PACKAGE_URI}...: give dvrk_model's meshes folder "
                                   f"(--meshes DIR), or set ${ENV_VARIABLE}, or source a workspace holding "
                                   "dvrk_model") from None
    if source is not None:
        text = localize_package_uris(text, source, document=str(path)).text
    prefix = urdf_prefix(text)
    psm = PsmModel(text, source=str(path), urdf_file=path, prefix=prefix)
    if not psm.model.existFrame(prefix + TIP_FRAME):
        raise DescriptionError(f"{path}: no {TIP_FRAME} link: not a PSM URDF the viewer can follow")
    return psm


def csv_columns(psm: PsmModel) -> np.ndarray:
    """For each of the model's actuated joints, its column in a joints CSV's ``q``
    (:data:`~psm_model.constants.PSM_JOINTS` order).

    Raises:
        DescriptionError: a joint matches none of psm-model's joints (the message lists them).
    """
    columns = []
    for name in psm.joint_names:
        short = name[len(psm.prefix):] if psm.prefix and name.startswith(psm.prefix) else name
        short = JOINT_ALIASES.get(short, short)
        if short not in PSM_JOINTS:
            raise DescriptionError(f"{psm.source}: joint {name!r} matches none of the joints of a joints CSV "
                                   f"({', '.join(PSM_JOINTS)})")
        columns.append(PSM_JOINTS.index(short))
    if len(set(columns)) != len(columns):
        raise DescriptionError(f"{psm.source}: two joints match the same CSV column ({', '.join(psm.joint_names)})")
    logger.info("%s: joints %s follow the CSV columns %s", psm.source, ", ".join(psm.joint_names),
                ", ".join(PSM_JOINTS[c] for c in columns))
    return np.array(columns, dtype=int)
