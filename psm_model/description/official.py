"""Other PSM URDFs (e.g. the official dVRK one): make them loadable by Pinocchio with mimics.

Pinocchio 4.1 refuses a ``continuous`` joint that mimics a ``revolute`` one ("Mimicking and
mimicked configuration spaces have different sizes"), and the official dVRK Classic PSM URDF
declares its parallelogram joints so. :func:`rewrite_continuous_mimics` declares such joints
``revolute`` with a +-2 pi limit (Pinocchio drops a mimic joint's limits anyway) and logs each
change.
"""

from __future__ import annotations

import logging
import math
import os
import xml.etree.ElementTree as ET
import re
from pathlib import Path

from psm_model.description.urdf_xml import parse_urdf
from psm_model.errors import DescriptionError

logger = logging.getLogger(__name__)


def rewrite_continuous_mimics(urdf_text: str, source: str = "<string>") -> tuple[str, list[str]]:
    """Declare every continuous mimic joint revolute.

    Args:
        urdf_text: the URDF document.
        source: a name for the document in messages.

    Returns:
        The rewritten document and the names of the joints that were changed.

    Raises:
        DescriptionError: the text is not XML or not a URDF ``<robot>``.
    """
    root = parse_urdf(urdf_text, source)
    changed = []
    for joint in root.iter("joint"):
        if joint.get("type") == "continuous" and joint.find("mimic") is not None:
            joint.set("type", "revolute")
            found = joint.find("limit")
            if found is None:
                limit = ET.SubElement(joint, "limit")
                limit.set("effort", "1000")
                limit.set("velocity", "10")
            else:
                limit = found
            limit.set("lower", repr(-2 * math.pi))
            limit.set("upper", repr(2 * math.pi))
            changed.append(str(joint.get("name")))
    for name in changed:
        logger.info("%s: continuous mimic joint %r declared revolute for Pinocchio", source, name)
    return ET.tostring(root, encoding="unicode"), changed


#: What only an unexpanded xacro holds: its elements or a ``${...}`` expression (a rendered URDF may keep
#: the xacro namespace on its root, and quote ``${...}`` in comments).
_XACRO = re.compile(r"<xacro:|\$\{")
#: An XML comment (a rendered URDF's comments may quote the xacro's ``${...}``).
_COMMENT = re.compile(r"<!--.*?-->", re.S)


def load_urdf_text_for_pinocchio(path: str | os.PathLike) -> str:
    """Read a URDF file and apply :func:`rewrite_continuous_mimics`.

    Raises:
        DescriptionError: a missing or unreadable file, or one that is not a URDF.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise DescriptionError(f"{path}: cannot read: {exc.strerror}") from None
    if _XACRO.search(_COMMENT.sub("", text)):  # urdfdom would print a screen of errors on an unexpanded ${...}
        raise DescriptionError(f"{path}: a xacro file, not a URDF: render it first (psm-urdf -o psm.urdf for "
                               "psm-model's, or: xacro FILE > psm.urdf)")
    rewritten, _ = rewrite_continuous_mimics(text, str(path))
    return rewritten
