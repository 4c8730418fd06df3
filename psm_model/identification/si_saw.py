"""The ``si-saw`` parameter set: the PSM Si's controller gravity file on the Si's physical chain.

The shipped ``urdf/params/si-saw.yaml`` is :func:`derive` of the controller's
``PSM_Si_physical.json`` (``scripts/derive_si_saw.py`` prints it). Unlike the general reduction
of a gravity file (:mod:`psm_model.description.saw_params`, which solves every first moment by
least squares), the components gravity cannot tell apart are taken from the file:

Gravity efforts depend on a body only through its mass and first moment. The masses are the
file's: yaw_link row 1's, pitch_link the sum of rows 3-5 (the three bars, which carry their
file masses as the xacro's fixed fractions), insertion_link row 7's less the instrument's four
nominal 1 g links (centred on their link origins). insertion_link's whole centre of mass is
row 7's body (the file's chain moved along the yaw axis onto psm-model's, less the
instrument's first moment: along the insertion axis gravity cannot see it, across it it would
trade with pitch_link's), pitch_link's along the pitch axis 0 (the file's bars lie in the plane
of the parallelogram) and yaw_link's along the yaw axis 0 (it does not act). The other four
(yaw_link's and pitch_link's x and y [m, link frames]) are the linear least-squares solution
that makes the model's gravity efforts the controller's over seeded configurations at the three
mounting pitches :data:`PITCHES` (their gravity directions span rcm_link's y-z plane, where
every mounting pitch's gravity lies, and gravity efforts are linear in gravity: so the match
holds at any mounting pitch). The bars' rule (one centre of mass
for all three) cannot place the translating second bar's first moment, which is fixed in
yaw_link: yaw_link's centre of mass takes it, which is why it is not row 1's. Rotational
inertias: the rbe501 set's, scaled by mass (the file has none).
"""

from __future__ import annotations

import numpy as np

from psm_model.backends.pinocchio import PsmModel
from psm_model.description.mounting import base_acceleration
from psm_model.description.params import PARAMETER_LINKS
from psm_model.description.saw_gc import GravityFile, controller_efforts, row_frames
from psm_model.description.saw_params import FREE_LINKS as FREE
from psm_model.description.saw_params import INSTRUMENT_MASS, arm_masses, first_moment_columns
from psm_model.description.urdf_statics import parse_chain

PITCHES = (0.0, np.pi / 2, -np.pi / 4)
#: The first-moment components solved by least squares: x and y of yaw_link and pitch_link
#: (indices into :func:`~psm_model.description.saw_params.first_moment_columns`' columns).
UNKNOWNS = (("yaw_link", 0), ("yaw_link", 1), ("pitch_link", 0), ("pitch_link", 1))


def _insertion_centre(gc, psm, mass: float) -> np.ndarray:
    """insertion_link's centre of mass [m, its frame]: row 7's body with the file's chain moved
    along the yaw axis so that its pitch1 pivot is psm-model's, less the instrument links' first
    moment (their origins at zero joints), over ``mass``."""
    q0 = np.zeros(psm.nq)
    frames = row_frames(gc, np.zeros((1, 7)))[0]
    yaw = np.asarray(psm.forward_kinematics(q0, "yaw_link"))
    pivot = np.asarray(psm.forward_kinematics(q0, "pitch1_bar_link"))[:3, 3]
    axis = yaw[:3, 2]
    shift = axis * (axis @ (pivot - frames[2, :3, 3]))
    centre = frames[6, :3, 3] + frames[6, :3, :3] @ gc.rows[6].com + shift
    insertion = np.asarray(psm.forward_kinematics(q0, "insertion_link"))
    moment = gc.rows[6].mass * (insertion[:3, :3].T @ (centre - insertion[:3, 3]))
    for link in PARAMETER_LINKS[3:]:
        origin = np.asarray(psm.forward_kinematics(q0, link))[:3, 3]
        moment -= INSTRUMENT_MASS * (insertion[:3, :3].T @ (origin - insertion[:3, 3]))
    return moment / mass


def derive(gc: GravityFile, samples: int = 40) -> tuple[dict[str, float], dict[str, np.ndarray], float]:
    """The masses [kg] and centres of mass [m, link frames] of yaw_link, pitch_link and
    insertion_link, and the largest yaw / pitch / insertion gravity residual [N m, N] on
    ``samples`` seeded configurations (instrument joints 0) at the mounting pitches PITCHES.

    The efforts are the Si full model's URDF statics, linear in the first moments
    (:func:`~psm_model.description.saw_params.first_moment_columns`): insertion_link's and
    the zero components are fixed, the :data:`UNKNOWNS` solved.
    """
    masses = arm_masses(gc)
    rng = np.random.default_rng(0)
    psm = PsmModel.from_variant(model="full", arm="si", params="rbe501")
    lower, upper = np.asarray(psm.lower_limits), np.asarray(psm.upper_limits)
    q = np.zeros((samples, psm.nq))
    q[:, :3] = lower[:3] + rng.random((samples, 3)) * (upper[:3] - lower[:3])
    centres = {link: np.zeros(3) for link in FREE}
    centres["insertion_link"] = _insertion_centre(gc, psm, masses["insertion_link"])
    accelerations = [base_acceleration(pitch) for pitch in PITCHES]
    fixed, columns = first_moment_columns(parse_chain(psm.urdf_text, psm.source),
                                          {name: q[:, k] for k, name in enumerate(("yaw", "pitch", "insertion"))},
                                          accelerations, dict.fromkeys(PARAMETER_LINKS, INSTRUMENT_MASS) | masses)
    insertion = 3 * FREE.index("insertion_link")
    base = fixed + columns[:, insertion:insertion + 3] @ (masses["insertion_link"] * centres["insertion_link"])
    # a unit change of a centre of mass moves its first moment by the link's mass
    A = np.stack([masses[link] * columns[:, 3 * FREE.index(link) + k] for link, k in UNKNOWNS], axis=1)
    target = np.concatenate([controller_efforts(gc, q, pitch) for pitch in PITCHES]).reshape(-1)
    x, *_ = np.linalg.lstsq(A, target - base, rcond=None)
    for (link, k), value in zip(UNKNOWNS, x):
        centres[link][k] += value
    residual = float(np.abs(base + A @ x - target).max())
    return masses, centres, residual
