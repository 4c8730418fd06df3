"""Parsing a URDF document's XML once, with one-line errors naming the document."""

from __future__ import annotations

import xml.etree.ElementTree as ET

from psm_model.errors import DescriptionError


def parse_urdf(urdf_text: str, document: str) -> ET.Element:
    """The ``<robot>`` element of a URDF text.

    Args:
        urdf_text: the URDF.
        document: the document's name (a path) for messages.

    Raises:
        DescriptionError: not XML (``document:line:column``), or not a ``<robot>``.
    """
    try:
        root = ET.fromstring(urdf_text)
    except ET.ParseError as exc:
        line, column = exc.position
        raise DescriptionError(f"{document}:{line}:{column + 1}: not valid XML: {exc.msg}") from None
    if root.tag != "robot":
        raise DescriptionError(f"{document}: the root element is <{root.tag}>, not <robot>")
    return root
