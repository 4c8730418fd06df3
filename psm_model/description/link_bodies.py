"""Which URDF bodies carry each link of a parameter set (the xacro's rule, read from the URDF).

A parameter set describes the links of :data:`~psm_model.description.params.PARAMETER_LINKS`;
the full model's parallelogram bars (:data:`~psm_model.description.params.PARALLELOGRAM_BODIES`)
share ``pitch_link``'s parameters. Both the identification's regressor and the reduction of a
controller gravity file use this one map.
"""

from __future__ import annotations

import numpy as np

from psm_model.description.params import PARALLELOGRAM_BODIES, PARAMETER_LINKS
from psm_model.description.urdf_statics import StaticChain, link_poses
from psm_model.errors import DescriptionError


def link_bodies(chain: StaticChain, prefix: str = "") -> dict[str, list[tuple[str, float, np.ndarray]]]:
    """Which URDF links carry each parameter-set link: ``set link -> [(URDF link, fraction,
    offset)]``, the body's first moment being ``fraction * (h - m * offset)`` for the set link's
    mass ``m`` and first moment ``h`` (the xacro's rule: a parallelogram body carries a fixed
    fraction of ``pitch_link``, its centre of mass where ``pitch_link``'s is, in the axes of the
    bar that turns with pitch, from ``yaw_link``'s origin, at zero pitch); a link of its own
    has fraction 1 and offset 0. URDF links are named with ``prefix``, set links without.

    Raises:
        DescriptionError: a URDF link with mass that no set link describes.
    """
    bodies: dict[str, list[tuple[str, float, np.ndarray]]] = {link: [] for link in PARAMETER_LINKS}
    bars = [prefix + link for link in PARALLELOGRAM_BODIES if chain.inertials.get(prefix + link, (0.0,))[0] > 0.0]
    for link, (mass, _) in chain.inertials.items():
        name = link[len(prefix):] if link.startswith(prefix) else link
        if name in PARAMETER_LINKS:
            bodies[name].append((link, 1.0, np.zeros(3)))
        elif mass > 0.0 and link not in bars:
            raise DescriptionError(f"link {link!r} has mass but no parameter-set link")
    if bars:
        poses = link_poses(chain, {}, 1)
        reference = bars[0]  # the first listed bar turns with pitch
        axes, origin = poses[reference][0, :3, :3], poses[prefix + "yaw_link"][0, :3, 3]
        total = sum(chain.inertials[link][0] for link in bars)
        for link in bars:
            offset = axes.T @ (poses[link][0, :3, 3] - origin)
            bodies["pitch_link"].append((link, chain.inertials[link][0] / total, offset))
    return bodies
