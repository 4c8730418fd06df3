"""A controller gravity file as a psm-model parameter set, reduced exactly through first moments.

Gravity efforts depend on a body only through its mass and its first moment (mass times
centre of mass). The controller's bodies ride on its rows (yaw; three parallelogram bars;
the insertion stage), psm-model's on its links; for a given variant (model, tool, arm) the
first moments of ``yaw_link``, ``pitch_link`` and ``insertion_link`` are solved (linear least
squares on the gravity regressor, samples at three independent gravity directions, so the
match holds at every mounting pitch) so that psm-model's yaw, pitch and insertion gravity
efforts equal the controller's. That is exact (to rounding) when the file's joint axes are
psm-model's; a file whose rounded angles tilt an axis (the shipped ``PSM_Si_physical.json``:
its three pitch angles sum to -3e-6 rad, not 0) leaves a residual, which is logged.

Assumptions, as the file holds no more: masses ``yaw_link`` = row 1's, ``pitch_link`` = rows
3 to 5's sum, ``insertion_link`` = row 7's less the instrument's; the instrument links
(roll to jaw, which the controller does not model) a nominal :data:`INSTRUMENT_MASS` each,
centred on their origins, so the instrument joints' gravity efforts are tiny (at most
``INSTRUMENT_MASS * 9.81 *`` the wrist's 9 mm offset); rotational inertias the ``rbe501``
set's, scaled by the mass ratio (the file's ``Ixx``... are not carried over: gravity does not
use them). A file with mass on row 6 (``insertion1``) is refused: the controller's insertion
effort (row 7's alone) then leaves that body out, which no rigid model reproduces.
"""

from __future__ import annotations

import hashlib
import logging
from functools import lru_cache
from pathlib import Path

import numpy as np

from psm_model.description.params import PARAMETER_LINKS, LinkInertial, ParameterSet, load_parameter_set
from psm_model.description.saw_gc import GravityFile, parse_gravity_file, row_efforts
from psm_model.errors import ParameterSetError

logger = logging.getLogger(__name__)

#: Nominal mass of each instrument link in a set read from a gravity file [kg].
INSTRUMENT_MASS = 1e-3
#: Its rotational inertia [kg m^2]: a 1 mm sphere of that mass, 2/5 m r^2.
INSTRUMENT_INERTIA = 4e-10
#: Largest yaw/pitch/insertion gravity residual treated as exact [N m, N].
EXACT = 1e-9
#: Arm configurations sampled for the reduction (each at three gravity directions).
SAMPLES = 12
_FREE_LINKS = ("yaw_link", "pitch_link", "insertion_link")


def _sample_configurations(psm, count: int, seed: int = 0) -> np.ndarray:
    """``count`` seeded arm configurations inside the limits, instrument joints at 0."""
    rng = np.random.default_rng(seed)
    lower, upper = np.asarray(psm.lower_limits, dtype=float), np.asarray(psm.upper_limits, dtype=float)
    q = np.zeros((count, psm.nq))
    q[:, :3] = lower[:3] + rng.random((count, 3)) * (upper[:3] - lower[:3])
    return q


def _masses(gc: GravityFile) -> dict[str, float]:
    rows = gc.rows
    if rows[5].mass > 0.0:
        raise ParameterSetError(f"{gc.label}: row 6 {rows[5].name!r} carries {rows[5].mass:g} kg: the controller's "
                                "insertion effort (row 7's alone) leaves that body out, which no rigid model "
                                "reproduces; move its mass to row 7")
    instrument = INSTRUMENT_MASS * (len(PARAMETER_LINKS) - 3)
    if rows[6].mass <= instrument:
        raise ParameterSetError(f"{gc.label}: row 7 {rows[6].name!r} must carry the insertion stage's mass "
                                f"(more than {instrument:g} kg), got {rows[6].mass:g} kg")
    return {"yaw_link": rows[0].mass or INSTRUMENT_MASS,
            "pitch_link": (rows[2].mass + rows[3].mass + rows[4].mass) or INSTRUMENT_MASS,
            "insertion_link": rows[6].mass - instrument}


def _controller_targets(gc: GravityFile, q: np.ndarray, gravities: np.ndarray) -> np.ndarray:
    """The controller's (yaw, pitch, insertion) efforts, (len(gravities) * N, 3)."""
    from psm_model.description.saw_gc import EFFORT_MAP, ROW_DRIVE

    qr = q[:, :3] @ ROW_DRIVE.T
    return np.concatenate([row_efforts(gc, qr, -g) @ EFFORT_MAP.T for g in gravities])


def reduce_first_moments(gc: GravityFile, psm, masses: dict[str, float]) -> tuple[dict[str, np.ndarray], float]:
    """The centres of mass [m, link frames] of :data:`_FREE_LINKS` that make ``psm``'s gravity
    efforts on yaw, pitch, insertion the controller's, and the largest residual [N m, N].

    Args:
        gc: the gravity file.
        psm: a :class:`psm_model.backends.pinocchio.PsmModel` of the variant (its inertials are not used).
        masses: kg for every link of :data:`PARAMETER_LINKS`.
    """
    from psm_model.identification.regressor import Regressor

    q = _sample_configurations(psm, SAMPLES)
    gravities = 9.81 * np.eye(3)
    regressor = Regressor(psm)
    saved = psm.gravity
    try:
        blocks = []
        for g in gravities:
            psm.gravity = g
            blocks.append(regressor.rigid(q, np.zeros_like(q), np.zeros_like(q))[:, :3, :])
    finally:
        psm.gravity = saved
    Y = np.concatenate(blocks)  # (3N, 3, 70)
    mass_columns = [10 * PARAMETER_LINKS.index(link) for link in PARAMETER_LINKS]
    fixed = Y[..., mass_columns] @ np.array([masses[link] for link in PARAMETER_LINKS])
    moment_columns = [10 * PARAMETER_LINKS.index(link) + k for link in _FREE_LINKS for k in (1, 2, 3)]
    A = Y[..., moment_columns].reshape(-1, len(moment_columns))
    b = (_controller_targets(gc, q, gravities) - fixed).reshape(-1)
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    residual = float(np.max(np.abs(A @ x - b)))
    moments = x.reshape(len(_FREE_LINKS), 3)
    return {link: moments[k] / masses[link] for k, link in enumerate(_FREE_LINKS)}, residual


def gravity_parameter_set(payload: bytes, path: str | Path, label: str, *, model: str = "full",
                          tool: str = "400006", arm: str = "classic") -> ParameterSet:
    """A controller gravity file's bytes as the parameter set of one variant (see the module
    docstring). Reductions are remembered for the process (a command loads a set more than once).

    Raises:
        ParameterSetError: an invalid file, or one no parameter set reproduces.
    """
    return _reduced(payload, str(path), label, model, tool, arm)


@lru_cache(maxsize=32)
def _reduced(payload: bytes, path: str, label: str, model: str, tool: str, arm: str) -> ParameterSet:
    from psm_model.backends.pinocchio import PsmModel

    gc = parse_gravity_file(payload, label, path)
    masses = dict.fromkeys(PARAMETER_LINKS, INSTRUMENT_MASS) | _masses(gc)
    psm = PsmModel.from_variant(model=model, tool=tool, params="rbe501", arm=arm)
    centres, residual = reduce_first_moments(gc, psm, masses)
    if residual > EXACT:
        logger.warning("%s: psm-model's %s %s arm reproduces the controller's gravity efforts to %.2g N m only: "
                       "the file's rounded angles tilt its joint axes off psm-model's", label, model, arm, residual)
    else:
        logger.info("%s: reduced to the %s %s arm; gravity efforts agree to %.2g N m", label, model, arm, residual)
    shapes = load_parameter_set("rbe501").links
    links = {}
    for link in PARAMETER_LINKS:
        if link in centres:
            inertia = shapes[link].inertia * (masses[link] / shapes[link].mass)
            links[link] = LinkInertial(mass=masses[link], com=centres[link], inertia=inertia)
        else:
            links[link] = LinkInertial(mass=INSTRUMENT_MASS, com=np.zeros(3), inertia=INSTRUMENT_INERTIA * np.eye(3))
    digest = hashlib.sha256(payload + f"\0saw-gc model={model} tool={tool} arm={arm}".encode()).hexdigest()
    return ParameterSet(name=Path(path).stem, path=Path(path), links=links, digest=digest)
