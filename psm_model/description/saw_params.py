"""A controller gravity file as a psm-model parameter set, reduced exactly through first moments.

Gravity efforts depend on a body only through its mass and its first moment (mass times
centre of mass). The controller's bodies ride on its rows (yaw; three parallelogram bars;
the insertion stage), psm-model's on its links; for a given variant (model, tool, arm) the
first moments of ``yaw_link``, ``pitch_link`` and ``insertion_link`` are solved (linear least
squares on the variant's URDF statics, :mod:`psm_model.description.urdf_statics`, no dynamics
backend; samples at three independent gravity directions, so the match holds at every mounting
pitch) so that psm-model's yaw, pitch and insertion gravity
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

from psm_model.description.link_bodies import link_bodies
from psm_model.description.params import PARAMETER_LINKS, LinkInertial, ParameterSet, load_yaml_parameter_set
from psm_model.description.saw_gc import EFFORT_MAP, ROW_DRIVE, GravityFile, parse_gravity_file, row_efforts
from psm_model.description.urdf_statics import StaticChain, holding_efforts, link_poses, parse_chain
from psm_model.description.xacro_run import run_xacro
from psm_model.errors import DescriptionError, ParameterSetError

logger = logging.getLogger(__name__)

#: Nominal mass of each instrument link in a set read from a gravity file [kg].
INSTRUMENT_MASS = 1e-3
#: Its rotational inertia [kg m^2]: a 1 mm sphere of that mass, 2/5 m r^2.
INSTRUMENT_INERTIA = 4e-10
#: Largest yaw/pitch/insertion gravity residual treated as exact [N m, N].
EXACT = 1e-9
#: Arm configurations sampled for the reduction (each at three gravity directions).
SAMPLES = 12
#: The links whose masses and first moments a gravity file gives (the instrument's are nominal).
FREE_LINKS = ("yaw_link", "pitch_link", "insertion_link")
#: The arm's joints, whose gravity efforts the controller computes.
ARM_JOINTS = ("yaw", "pitch", "insertion")


def _sample_configurations(chain: StaticChain, count: int, seed: int = 0) -> dict[str, np.ndarray]:
    """``count`` seeded values of yaw, pitch, insertion inside their URDF limits (the instrument's at 0)."""
    rng = np.random.default_rng(seed)
    limits = {joint.name: joint.limits for joint in chain.joints if joint.limits is not None}
    missing = [name for name in ARM_JOINTS if name not in limits]
    if missing:
        raise DescriptionError(f"the arm's URDF gives no limits for {', '.join(missing)}")
    return {name: limits[name][0] + rng.random(count) * (limits[name][1] - limits[name][0]) for name in ARM_JOINTS}


def arm_masses(gc: GravityFile) -> dict[str, float]:
    """The masses [kg] of :data:`FREE_LINKS` a gravity file gives (see the module docstring).

    Raises:
        ParameterSetError: mass on row 6, or row 7 lighter than the instrument.
    """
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


def _controller_targets(gc: GravityFile, q: dict[str, np.ndarray], accelerations: np.ndarray) -> np.ndarray:
    """The controller's (yaw, pitch, insertion) efforts, (len(accelerations) * N, 3)."""
    qr = np.stack([q[name] for name in ARM_JOINTS], axis=-1) @ ROW_DRIVE.T
    return np.concatenate([row_efforts(gc, qr, a) @ EFFORT_MAP.T for a in accelerations])


def _loads(bodies, masses: dict[str, float], moments: dict[str, np.ndarray]) -> dict[str, tuple[float, np.ndarray]]:
    """URDF link -> (mass, first moment) for the set links' masses and first moments."""
    loads = {}
    for link, carriers in bodies.items():
        for body, fraction, offset in carriers:
            loads[body] = (fraction * masses[link], fraction * (moments[link] - masses[link] * offset))
    return loads


def first_moment_columns(chain: StaticChain, q: dict[str, np.ndarray], accelerations,
                         masses: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """The variant's yaw, pitch, insertion gravity efforts [N m, N], which are linear in the first
    moments: ``efforts = fixed + columns @ h`` with ``h`` the first moments [kg m, link frames]
    of :data:`FREE_LINKS` stacked (x, y, z of each), every other link centred on its origin.

    Args:
        chain: the variant's URDF statics (:func:`psm_model.description.urdf_statics.parse_chain`).
        q: yaw, pitch, insertion [rad, m] by name, (N,) each (the instrument's at 0).
        accelerations: (K, 3) base accelerations [m/s^2, root frame] (gravity's negatives).
        masses: kg for every link of :data:`PARAMETER_LINKS`.

    Returns:
        ``fixed`` (K * N * 3,) and ``columns`` (K * N * 3, 9), acceleration-major, then sample,
        then joint.
    """
    poses = link_poses(chain, q, len(next(iter(q.values()))))
    bodies = link_bodies(chain)
    zero = {link: np.zeros(3) for link in PARAMETER_LINKS}

    def efforts(loads):
        return np.concatenate([holding_efforts(chain, poses, a, loads, ARM_JOINTS) for a in accelerations])

    fixed = efforts(_loads(bodies, masses, zero)).reshape(-1)
    columns = []
    for link in FREE_LINKS:
        for k in range(3):
            unit = dict(zero, **{link: np.eye(3)[k]})
            columns.append((efforts(_loads(bodies, dict.fromkeys(masses, 0.0), unit))).reshape(-1))
    return fixed, np.stack(columns, axis=-1)


def reduce_first_moments(gc: GravityFile, chain: StaticChain, masses: dict[str, float]) -> tuple[dict[str, np.ndarray], float]:
    """The centres of mass [m, link frames] of :data:`FREE_LINKS` that make the variant's gravity
    efforts on yaw, pitch, insertion the controller's, and the largest residual [N m, N].

    Args:
        gc: the gravity file.
        chain: the variant's URDF statics (:func:`psm_model.description.urdf_statics.parse_chain`).
        masses: kg for every link of :data:`PARAMETER_LINKS`.
    """
    q = _sample_configurations(chain, SAMPLES)
    accelerations = -9.81 * np.eye(3)  # three independent gravity directions: every mounting pitch
    fixed, A = first_moment_columns(chain, q, accelerations, masses)
    b = _controller_targets(gc, q, accelerations).reshape(-1) - fixed
    x, *_ = np.linalg.lstsq(A, b, rcond=None)
    residual = float(np.max(np.abs(A @ x - b)))
    moments = x.reshape(len(FREE_LINKS), 3)
    return {link: moments[k] / masses[link] for k, link in enumerate(FREE_LINKS)}, residual


def gravity_set_links(masses: dict[str, float], centres: dict[str, np.ndarray],
                      shapes: ParameterSet) -> dict[str, LinkInertial]:
    """The links of a set read from a gravity file: each link of ``centres`` with its mass [kg]
    and centre of mass [m, link frame] and ``shapes``' rotational inertia scaled by the mass
    ratio; every other link (the instrument's) :data:`INSTRUMENT_MASS` on its origin with
    :data:`INSTRUMENT_INERTIA`."""
    links = {}
    for link in PARAMETER_LINKS:
        if link in centres:
            inertia = shapes.links[link].inertia * (masses[link] / shapes.links[link].mass)
            links[link] = LinkInertial(mass=masses[link], com=np.asarray(centres[link], float), inertia=inertia)
        else:
            links[link] = LinkInertial(mass=INSTRUMENT_MASS, com=np.zeros(3), inertia=INSTRUMENT_INERTIA * np.eye(3))
    return links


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
    gc = parse_gravity_file(payload, label, path)
    masses = dict.fromkeys(PARAMETER_LINKS, INSTRUMENT_MASS) | arm_masses(gc)
    shapes = load_yaml_parameter_set("rbe501")
    urdf = run_xacro({"model": model, "tool": tool, "arm": arm, "prefix": ""}, shapes.to_yaml())
    centres, residual = reduce_first_moments(gc, parse_chain(urdf, f"the {model} {arm} arm"), masses)
    if residual > EXACT:
        logger.warning("%s: psm-model's %s %s arm reproduces the controller's gravity efforts to %.2g N m only: "
                       "the file's rounded angles tilt its joint axes off psm-model's", label, model, arm, residual)
    else:
        logger.info("%s: reduced to the %s %s arm; gravity efforts agree to %.2g N m", label, model, arm, residual)
    links = gravity_set_links(masses, centres, shapes)
    digest = hashlib.sha256(payload + f"\0saw-gc model={model} tool={tool} arm={arm}".encode()).hexdigest()
    return ParameterSet(name=Path(path).stem, path=Path(path), links=links, digest=digest)
