"""The benchmarks of scripts/bench.py: what is timed, how, and the checks of what is timed.

:func:`build` sets up the timed calls (:class:`Benchmark`) on the ``full`` model (tool 400006,
the rbe501 inertial set) and checks each computation first; :func:`run_interleaved` measures
them round-robin (medians, minima and quartiles in microseconds per call, sample or pose);
:func:`ratios_and_targets` compares the figures; :func:`run_scaling` and :func:`run_excite`
time the longer runs. Progress goes to any object with ``update(message)`` and ``close()``
(the script passes the command line's ``Progress``). Speed is never a pass/fail criterion;
:func:`failed_checks` judges only results, against :data:`CHECK_TOLERANCES`.
"""

from __future__ import annotations

import gc
import math
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Protocol

import numpy as np
import pinocchio as pin

from psm_model import ik, trajectory
from psm_model.backends import load_model
from psm_model.backends.poe import PoeModel
from psm_model.derivatives import spline_rates
from psm_model.inverse_dynamics import effort_profile
from psm_model.io import format_rows, read_table
from psm_model.validation.dh_table import DH_ROWS, TIP_ROW, TOOL_SHAFT


class Progress(Protocol):
    """Where progress goes: one transient line, replaced by each update and cleared by close."""

    def update(self, message: str) -> None: ...

    def close(self) -> None: ...


#: The single calls compared: (name, bare Pinocchio key, PsmModel key, PoeModel key) [us]. Each
#: bare key times the bare Pinocchio calls that return what PsmModel returns (for FK the 4 x 4
#: array, ``.homogeneous``; ``fk_pinocchio_se3_us`` times them without it).
SINGLE_CALLS = (
    ("FK", "fk_pinocchio_raw_us", "fk_pinocchio_us", "fk_poe_us"),
    ("frame Jacobian", "jacobian_pinocchio_raw_us", "jacobian_pinocchio_us", "jacobian_poe_us"),
    ("RNEA", "rnea_pinocchio_raw_us", "rnea_pinocchio_us", "rne_poe_us"),
    ("mass matrix", "crba_pinocchio_raw_us", "crba_pinocchio_us", "mass_matrix_poe_us"),
    ("gravity", "gravity_pinocchio_raw_us", "gravity_pinocchio_us", "gravity_poe_us"),
)
#: The single-call target: PsmModel at most this many times the bare Pinocchio call.
SINGLE_CALL_TARGET = 2.0

#: Keys that every run writes (microseconds).
REQUIRED_KEYS = tuple(key for _, *keys in SINGLE_CALLS for key in keys) + ("fk_pinocchio_se3_us",
    "id_batch_pinocchio_us_per_sample", "id_batch_poe_us_per_sample",
    "ik_closed_form_us_per_pose", "ik_closed_form_batch_us_per_pose", "ik_iterative_us_per_pose",
    "rnea_in_parallel_us_per_sample",
)

#: ik_LM convergence threshold on E = 1/2 e^T e (e: position [m] and angle-axis [rad] error):
#: 1e-22 is |e| < 1.4e-11, the tolerance of psm-model's iterative method (1e-11 m and rad).
IK_LM_TOLERANCE = 1e-22
#: roboticstoolbox's own default threshold, timed as well for reference.
IK_LM_DEFAULT_TOLERANCE = 1e-6
#: Threads of pin.rneaInParallel (psm-id's reference).
THREADS = 2
SEED = 20261212


@dataclass
class Sizes:
    """Problem sizes and timing effort of a run."""

    id_samples: int = 10_000
    ik_poses: int = 1_000
    rounds: int = 15
    min_time: float = 0.02  # s per timed measurement
    scaling: tuple = (100, 1_000, 10_000, 100_000)
    scaling_repeats: int = 5


QUICK = Sizes(id_samples=1_000, ik_poses=100, rounds=3, min_time=0.002, scaling=(100, 1_000), scaling_repeats=1)
#: ``--check``: every benchmark runs, at sizes that take about a second of timing.
CHECK = Sizes(id_samples=200, ik_poses=20, rounds=2, min_time=0.0005, scaling=(100,), scaling_repeats=1)

#: What ``--check`` requires of the computations it times (the same check names as the JSON's
#: ``checks``): the largest difference allowed [N m, N for efforts; m, rad for the IK residuals].
CHECK_TOLERANCES = {
    "single_call_poe_vs_pinocchio_max_abs": 1e-9,
    "id_batch_pinocchio_vs_rnea_in_parallel_max_abs": 1e-12,
    "id_batch_poe_vs_pinocchio_max_relative": 1e-8,
    "ik_closed_form_batch_residual_m_rad": 1e-10,
    "ik_closed_form_single_residual_m_rad": 1e-10,
    "ik_iterative_residual_m_rad": 1e-8,
    "rtb_ik_LM_residual_m_rad": 1e-9,
    "rtb_arm_fk_vs_pinocchio_max_abs": 1e-12,
    "rtb_rne_vs_pinocchio_simplified_max_relative": 1e-9,
}


@dataclass
class Benchmark:
    """One timed call: ``function()`` does ``units`` units of work (calls, samples or poses)."""

    key: str
    label: str
    function: Callable[..., object]
    units: int = 1
    unit: str = "call"
    warmup: int = 1
    repeat: int = 1
    samples: list = field(default_factory=list)

    def calibrate(self, min_time: float) -> None:
        """Warm up, then choose how many calls one measurement makes (at least ``min_time`` s)."""
        self.function()
        started = time.perf_counter()
        self.function()
        once = max(time.perf_counter() - started, 1e-7)
        self.repeat = max(1, int(math.ceil(min_time / once)))

    def measure(self) -> None:
        """One measurement (after ``warmup`` untimed calls): microseconds per unit, appended to :attr:`samples`."""
        function, repeat = self.function, self.repeat
        for _ in range(self.warmup):
            function()
        started = time.perf_counter()
        for _ in range(repeat):
            function()
        elapsed = time.perf_counter() - started
        self.samples.append(elapsed / repeat / self.units * 1e6)

    @property
    def median(self) -> float:
        return statistics.median(self.samples)

    @property
    def minimum(self) -> float:
        return min(self.samples)

    @property
    def spread(self) -> tuple[float, float]:
        """The lower and upper quartiles of the measurements [us]."""
        if len(self.samples) < 4:
            return min(self.samples), max(self.samples)
        quartiles = statistics.quantiles(self.samples, n=4)
        return quartiles[0], quartiles[2]


def run_interleaved(benchmarks: list[Benchmark], sizes: Sizes, progress: Progress) -> None:
    """Calibrate every benchmark, then measure them round-robin, ``sizes.rounds`` times."""
    for k, bench in enumerate(benchmarks):
        progress.update(f"bench: warm-up {k + 1}/{len(benchmarks)} ({bench.label})")
        bench.calibrate(sizes.min_time)
    enabled = gc.isenabled()
    try:
        for r in range(sizes.rounds):
            shift = r % len(benchmarks)
            for bench in benchmarks[shift:] + benchmarks[:shift]:
                progress.update(f"bench: round {r + 1}/{sizes.rounds} ({bench.label})")
                gc.collect()
                gc.disable()
                try:
                    bench.measure()
                finally:
                    if enabled:
                        gc.enable()
    finally:
        if enabled:
            gc.enable()



# ---------------------------------------------------------------------------------- problems
def ik_path(poses: int):
    """The benchmark path: the default crown, uniform parameter timing (no crowding at the ends)."""
    return trajectory.crown(samples=poses, timing="uniform")


def joint_trajectory(psm, samples: int):
    """t (N,), q (N, nq) of a crown solved by the closed form (what psm-ik writes), jaw at 0."""
    path = trajectory.crown(samples=samples, duration=10.0)
    result = ik.solve_path(psm, path)
    result.raise_for_status()
    q = np.zeros((samples, psm.nq))
    q[:, :6] = result.q
    return np.asarray(path.t, dtype=float), q


def tip_residuals(psm, q6: np.ndarray, targets: np.ndarray) -> tuple[float, float]:
    """Worst tip position [m] and orientation [rad] residual of arm joints (N, 6) through Pinocchio FK."""
    q = np.zeros((len(q6), psm.nq))
    q[:, :6] = q6
    position, orientation = ik.pose_residuals(psm.forward_kinematics(q), targets)
    return float(position.max()), float(orientation.max())


# ---------------------------------------------------------------------------------- roboticstoolbox
def rtb_robots(psm, simplified):
    """The PSM as roboticstoolbox DHRobots from the modified-DH table, or None without the package.

    Returns (arm, dynamic): ``arm`` the six DH rows and the fixed tip row as its tool (for
    IK), ``dynamic`` the same rows plus the jaw (a seventh row, identity at zero, about the
    wrist-yaw z axis) carrying the inertial parameters of the ``simplified`` variant.
    """
    try:
        import roboticstoolbox as rtb
        from spatialmath import SE3
    except ImportError:
        return None
    lower, upper = psm.lower_limits, psm.upper_limits

    def rows(with_jaw: bool, inertial: bool):
        links = []
        for alpha, a, d, offset, kind in DH_ROWS:  # psm_model.validation.dh_table, tool 400006
            if kind == "prismatic":
                links.append(rtb.PrismaticMDH(alpha=alpha, a=a, theta=offset, offset=d))
            else:
                links.append(rtb.RevoluteMDH(alpha=alpha, a=a, d=TOOL_SHAFT["400006"] if d is None else d,
                                             offset=offset))
        if with_jaw:
            links.append(rtb.RevoluteMDH(alpha=0.0, a=0.0, d=0.0, offset=0.0))
        for k, link in enumerate(links):
            link.qlim = [lower[k], upper[k]]
            if inertial:
                inertia = simplified.model.inertias[k + 1]  # body k+1's frame is DH frame k+1
                link.m = inertia.mass
                link.r = np.array(inertia.lever)
                link.I = np.array(inertia.inertia)
                link.Jm, link.B, link.Tc, link.G = 0.0, 0.0, [0.0, 0.0], 1.0
        return links

    alpha, a, d, theta = TIP_ROW
    tool = SE3.Rx(alpha) * SE3.Tx(a) * SE3.Rz(theta) * SE3.Tz(d)  # the fixed tip row
    arm = rtb.DHRobot(rows(False, False), tool=tool, name="PSM (dVRK modified DH)")
    dynamic = rtb.DHRobot(rows(True, True), name="PSM serial, rbe501 inertias")
    dynamic.gravity = simplified.gravity
    return rtb, arm, dynamic


def ik_lm_path(ets, poses: np.ndarray, q0: np.ndarray, tolerance: float):
    """ik_LM along the path, each pose seeded with the previous answer: (q (N, 6), successes)."""
    q = np.array(q0, dtype=float)
    out = np.empty((len(poses), 6))
    successes = 0
    for k in range(len(poses)):
        solution = ets.ik_LM(poses[k], q0=q, tol=tolerance)
        q = solution.q
        out[k] = q
        successes += bool(solution.success)
    return out, successes


# ---------------------------------------------------------------------------------- main benchmark
def build(sizes: Sizes, single_calls_only: bool = False):
    """The benchmarks and the checks made while setting them up (only the single calls if asked)."""
    rng = np.random.default_rng(SEED)
    psm: Any = load_model("full", params="rbe501")
    simplified = load_model("simplified", params="rbe501")
    poe = PoeModel.from_urdf(psm.urdf_path, gravity=psm.gravity)
    q = psm.random_configuration(rng)
    v = rng.normal(size=psm.nv)
    a = rng.normal(size=psm.nv)
    checks: dict = {}
    benchmarks = single_call_benchmarks(psm, poe, q, v, a, checks)
    if single_calls_only:
        return benchmarks, checks
    n = sizes.id_samples
    benchmarks += id_benchmarks(psm, poe, n, checks)
    path = ik_path(sizes.ik_poses)
    benchmarks += ik_benchmarks(psm, path, checks)
    benchmarks += rtb_benchmarks(psm, simplified, path.transforms, (q, v, a), n, rng, checks)
    benchmarks += wrench_benchmarks(rng)
    return benchmarks, checks


def single_call_benchmarks(psm, poe, q, v, a, checks: dict) -> list[Benchmark]:
    """One sample (q, v, a) through PsmModel, PoeModel and the bare Pinocchio calls; their agreement into ``checks``."""
    model = psm.model
    data = model.createData()  # the bare calls' own Data
    tip = model.getFrameId("tool_tip_link")
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    world = pin.Convention.WORLD

    checks["single_call_poe_vs_pinocchio_max_abs"] = float(max(
        np.abs(poe.forward_kinematics(q) - psm.forward_kinematics(q)).max(),
        np.abs(poe.frame_jacobian(q) - psm.frame_jacobian(q)).max(),
        np.abs(poe.rnea(q, v, a) - psm.rnea(q, v, a)).max(),
        np.abs(poe.mass_matrix(q) - psm.mass_matrix(q)).max(),
        np.abs(poe.gravity_torque(q) - psm.gravity_torque(q)).max()))
    pin.forwardKinematics(model, data, q)
    bare_mass = pin.crba(model, data, q, world)
    checks["single_call_pinocchio_vs_bare_max_abs"] = float(max(
        np.abs(pin.updateFramePlacement(model, data, tip).homogeneous - psm.forward_kinematics(q)).max(),
        np.abs(pin.computeFrameJacobian(model, data, q, tip, lwa) - psm.frame_jacobian(q)).max(),
        np.abs(pin.rnea(model, data, q, v, a) - psm.rnea(q, v, a)).max(),
        np.abs(np.triu(bare_mass) + np.triu(bare_mass, 1).T - psm.mass_matrix(q)).max(),
        np.abs(pin.computeGeneralizedGravity(model, data, q) - psm.gravity_torque(q)).max()))

    # Each PsmModel call is measured right before its bare call (the pair shares the machine's
    # load in every round: see paired_ratios), then the PoeModel's.
    return [
        Benchmark("fk_pinocchio_us", "FK, PsmModel (Pinocchio)", lambda: psm.forward_kinematics(q)),
        Benchmark("fk_pinocchio_raw_us", "FK, bare pin calls to the same 4 x 4 array",
                  lambda: (pin.forwardKinematics(model, data, q), pin.updateFramePlacement(model, data, tip).homogeneous)),
        Benchmark("fk_pinocchio_se3_us", "FK, bare pin calls to an SE3 (no array)",
                  lambda: (pin.forwardKinematics(model, data, q), pin.updateFramePlacement(model, data, tip))),
        Benchmark("fk_poe_us", "FK, PoeModel", lambda: poe.forward_kinematics(q)),
        Benchmark("jacobian_pinocchio_us", "Jacobian, PsmModel", lambda: psm.frame_jacobian(q)),
        Benchmark("jacobian_pinocchio_raw_us", "Jacobian, bare pin call",
                  lambda: pin.computeFrameJacobian(model, data, q, tip, lwa)),
        Benchmark("jacobian_poe_us", "Jacobian, PoeModel", lambda: poe.frame_jacobian(q)),
        Benchmark("rnea_pinocchio_us", "RNEA, PsmModel", lambda: psm.rnea(q, v, a)),
        Benchmark("rnea_pinocchio_raw_us", "RNEA, bare pin call", lambda: pin.rnea(model, data, q, v, a)),
        Benchmark("rne_poe_us", "RNE, PoeModel", lambda: poe.rnea(q, v, a)),
        Benchmark("crba_pinocchio_us", "mass matrix, PsmModel (CRBA)", lambda: psm.mass_matrix(q)),
        Benchmark("crba_pinocchio_raw_us", "CRBA, bare pin call", lambda: pin.crba(model, data, q, world)),
        Benchmark("mass_matrix_poe_us", "mass matrix, PoeModel", lambda: poe.mass_matrix(q)),
        Benchmark("gravity_pinocchio_us", "gravity, PsmModel", lambda: psm.gravity_torque(q)),
        Benchmark("gravity_pinocchio_raw_us", "gravity, bare pin call",
                  lambda: pin.computeGeneralizedGravity(model, data, q)),
        Benchmark("gravity_poe_us", "gravity, PoeModel", lambda: poe.gravity_torque(q)),
    ]


def id_benchmarks(psm, poe, n: int, checks: dict) -> list[Benchmark]:
    """psm-id's code path on an n-sample joint trajectory, and pin.rneaInParallel on the same samples [per sample]."""
    model = psm.model
    t, Q = joint_trajectory(psm, n)
    V, A = spline_rates(t, Q)
    pool = pin.ModelPool(model, THREADS)
    Qf, Vf, Af = (np.asfortranarray(x.T) for x in (Q, V, A))
    tau = np.zeros((psm.nv, n), order="F")
    pin.rneaInParallel(THREADS, pool, Qf, Vf, Af, tau)
    pin_efforts = effort_profile(psm, t, Q, V, A).effort
    poe_efforts = effort_profile(poe, t, Q, V, A).effort
    scale = np.abs(tau.T).max(axis=0)
    checks["id_batch_pinocchio_vs_rnea_in_parallel_max_abs"] = float(np.abs(pin_efforts - tau.T).max())
    checks["id_batch_poe_vs_pinocchio_max_relative"] = float((np.abs(poe_efforts - pin_efforts) / scale).max())
    return [
        Benchmark("rnea_in_parallel_us_per_sample", f"pin.rneaInParallel, {THREADS} threads",
                  lambda: pin.rneaInParallel(THREADS, pool, Qf, Vf, Af, tau), n, "sample", warmup=3),
        Benchmark("id_batch_pinocchio_us_per_sample", "psm-id path, pinocchio, rates given",
                  lambda: effort_profile(psm, t, Q, V, A), n, "sample", warmup=3),
        Benchmark("id_batch_poe_us_per_sample", "psm-id path, poe, rates given",
                  lambda: effort_profile(poe, t, Q, V, A), n, "sample"),
        Benchmark("id_batch_pinocchio_spline_us_per_sample", "psm-id path, pinocchio, spline rates",
                  lambda: effort_profile(psm, t, Q), n, "sample", warmup=3),
        Benchmark("id_batch_poe_spline_us_per_sample", "psm-id path, poe, spline rates",
                  lambda: effort_profile(poe, t, Q), n, "sample"),
    ]


def ik_benchmarks(psm, path, checks: dict) -> list[Benchmark]:
    """IK along ``path``: the closed form pose by pose and batched, and the iterative method [per pose]."""
    poses = path.transforms
    geometry = ik.geometry_of(psm)

    def closed_form_single():
        previous = None
        for pose in poses:
            previous = ik.solve_pose(geometry, pose, q_previous=previous).q[0]
        return previous

    batch = ik.solve_pose(geometry, poses)
    checks["ik_closed_form_solve_path_vs_solve_pose_max_abs"] = float(
        np.abs(ik.solve_path(psm, path).q - batch.q).max())
    iterative = ik.solve_path(psm, path, method="iterative")
    single = np.array([ik.solve_pose(geometry, pose).q[0] for pose in poses])
    checks["ik_closed_form_batch_residual_m_rad"] = tip_residuals(psm, batch.q, poses)
    checks["ik_closed_form_single_residual_m_rad"] = tip_residuals(psm, single, poses)
    checks["ik_iterative_residual_m_rad"] = tip_residuals(psm, iterative.q, poses)
    checks["ik_iterative_converged"] = f"{int(np.count_nonzero(iterative.status == 0))}/{len(poses)}"
    checks["ik_iterative_mean_iterations"] = float(iterative.iterations.mean())
    return [
        Benchmark("ik_closed_form_us_per_pose", "closed-form IK, one call per pose", closed_form_single,
                  len(poses), "pose"),
        Benchmark("ik_closed_form_batch_us_per_pose", f"closed-form IK, {len(poses)} poses at once",
                  lambda: ik.solve_pose(geometry, poses), len(poses), "pose"),
        Benchmark("ik_closed_form_batch_solve_path_us_per_pose", "closed form, solve_path(CartesianPath)",
                  lambda: ik.solve_path(psm, path), len(poses), "pose"),
        Benchmark("ik_iterative_us_per_pose", "iterative IK, warm-started path",
                  lambda: ik.solve_path(psm, path, method="iterative"), len(poses), "pose"),
    ]


def rtb_benchmarks(psm, simplified, poses, sample, n: int, rng, checks: dict) -> list[Benchmark]:
    """roboticstoolbox's ik_LM along ``poses`` and its rne on the serial PSM ([] without the package).

    ``sample`` is the single calls' (q, v, a); the rne batch has ``n`` rows drawn from ``rng``.
    """
    q, v, a = sample
    benchmarks: list[Benchmark] = []
    robots = rtb_robots(psm, simplified)
    if robots is not None:
        rtb, arm, dynamic = robots
        ets = arm.ets()
        seed = np.array(ik.HOME_CONFIGURATION)
        for tolerance, key in ((IK_LM_TOLERANCE, "rtb_ik_LM"), (IK_LM_DEFAULT_TOLERANCE, "rtb_ik_LM_default_tol")):
            answers, successes = ik_lm_path(ets, poses, seed, tolerance)
            checks[f"{key}_residual_m_rad"] = tip_residuals(psm, answers, poses)
            checks[f"{key}_successes"] = f"{successes}/{len(poses)}"
            benchmarks.append(Benchmark(f"{key}_us_per_pose",
                                        f"rtb ik_LM (tol {tolerance:g}), warm-started path",
                                        lambda tolerance=tolerance: ik_lm_path(ets, poses, seed, tolerance),
                                        len(poses), "pose"))
        checks["rtb_arm_fk_vs_pinocchio_max_abs"] = float(np.abs(ets.eval(q[:6]) - psm.forward_kinematics(
            np.r_[q[:6], 0.0])).max())
        # rne on the serial variant against Pinocchio on the same variant.
        qs = simplified.random_configuration(rng)
        Qs = simplified.random_configuration(rng, n)
        Vs, As = rng.normal(size=(n, simplified.nv)), rng.normal(size=(n, simplified.nv))
        reference = simplified.rnea(Qs, Vs, As)
        checks["rtb_rne_vs_pinocchio_simplified_max_relative"] = float(
            (np.abs(dynamic.rne(Qs, Vs, As) - reference) / np.abs(reference).max(axis=0)).max())
        pool_s = pin.ModelPool(simplified.model, THREADS)
        Qsf, Vsf, Asf = (np.asfortranarray(x.T) for x in (Qs, Vs, As))
        tau_s = np.zeros((simplified.nv, n), order="F")
        model_s, data_s = simplified.model, simplified.data
        benchmarks += [
            Benchmark("rtb_rne_us", "rtb rne, serial PSM, one call", lambda: dynamic.rne(qs, v, a)),
            Benchmark("rnea_pinocchio_simplified_us", "RNEA, PsmModel, simplified", lambda: simplified.rnea(qs, v, a)),
            Benchmark("rnea_pinocchio_simplified_raw_us", "RNEA, bare pin call, simplified",
                      lambda: pin.rnea(model_s, data_s, qs, v, a)),
            Benchmark("rtb_rne_batch_us_per_sample", f"rtb rne, serial PSM, {n} rows", lambda: dynamic.rne(Qs, Vs, As),
                      n, "sample"),
            Benchmark("rnea_in_parallel_simplified_us_per_sample", "pin.rneaInParallel, simplified",
                      lambda: pin.rneaInParallel(THREADS, pool_s, Qsf, Vsf, Asf, tau_s), n, "sample", warmup=3),
        ]
    return benchmarks


def wrench_benchmarks(rng) -> list:
    """psm_model.wrench's observer (wpi2018, simplified): one streaming update, and a batch per sample."""
    from psm_model.wrench import WrenchEstimator

    arm: Any = load_model("simplified", params="wpi2018")
    estimator = WrenchEstimator(arm, arm.variant.parameter_set.actuation)
    count = 2000
    t = np.arange(count) * 1e-3
    q = arm.random_configuration(rng, count)
    v, tau = rng.normal(size=(count, arm.nv)), rng.normal(size=(count, arm.nv))
    clock = iter(range(1, 10 ** 9))
    estimator.update(0.0, q[0], v[0], tau[0])
    return [Benchmark("wrench_observer_update_us", "wrench observer, one streaming update (1 kHz loop)",
                      lambda: estimator.update(next(clock) * 1e-3, q[1], v[1], tau[1])),
            Benchmark("wrench_observer_batch_us_per_sample", f"wrench observer, batch of {count}",
                      lambda: estimator.run(t, q, v, tau), count, "sample")]


def ratios_and_targets(figures: dict, paired: dict | None = None) -> tuple[dict, dict]:
    """Ratios between figures, and the targets with whether each is met (None: not measured).

    ``paired`` (from :func:`paired_ratios`) joins the ratios, and the single-call targets judge
    those where given.
    """
    ratios = figure_ratios(figures) | (paired or {})
    return ratios, targets_met(ratios)


def paired_ratios(benchmarks: list[Benchmark]) -> dict:
    """Each single call's PsmModel / bare ratio taken round by round, then the median [us / us].

    The two are measured back to back in each round, so a load that slows one round slows
    both: the median of the rounds' ratios is steadier on a shared machine than the ratio of
    the two medians. Keys ``<call>_wrapper_over_raw_paired``; calls not timed are left out.
    """
    by_key = {bench.key: bench for bench in benchmarks}
    ratios = {}
    for _, raw, wrapper, _ in SINGLE_CALLS:
        if raw in by_key and wrapper in by_key:
            pairs = zip(by_key[wrapper].samples, by_key[raw].samples)
            ratios[f"{wrapper[:-3]}_wrapper_over_raw_paired"] = statistics.median(w / b for w, b in pairs)
    return ratios


def figure_ratios(figures: dict) -> dict:
    """The ratios between timed figures [us / us] that both were measured for."""
    def ratio(a, b):
        return figures[a] / figures[b] if a in figures and b in figures else None

    ratios = {
        "fk_poe_over_pinocchio": ratio("fk_poe_us", "fk_pinocchio_us"),
        "jacobian_poe_over_pinocchio": ratio("jacobian_poe_us", "jacobian_pinocchio_us"),
        "rne_poe_over_pinocchio": ratio("rne_poe_us", "rnea_pinocchio_us"),
        "mass_matrix_poe_over_pinocchio": ratio("mass_matrix_poe_us", "crba_pinocchio_us"),
        "fk_pinocchio_wrapper_over_raw": ratio("fk_pinocchio_us", "fk_pinocchio_raw_us"),
        "fk_pinocchio_wrapper_over_se3": ratio("fk_pinocchio_us", "fk_pinocchio_se3_us"),
        "jacobian_pinocchio_wrapper_over_raw": ratio("jacobian_pinocchio_us", "jacobian_pinocchio_raw_us"),
        "rnea_pinocchio_wrapper_over_raw": ratio("rnea_pinocchio_us", "rnea_pinocchio_raw_us"),
        "crba_pinocchio_wrapper_over_raw": ratio("crba_pinocchio_us", "crba_pinocchio_raw_us"),
        "gravity_pinocchio_wrapper_over_raw": ratio("gravity_pinocchio_us", "gravity_pinocchio_raw_us"),
        "fk_poe_over_raw": ratio("fk_poe_us", "fk_pinocchio_raw_us"),
        "jacobian_poe_over_raw": ratio("jacobian_poe_us", "jacobian_pinocchio_raw_us"),
        "rne_poe_over_raw": ratio("rne_poe_us", "rnea_pinocchio_raw_us"),
        "mass_matrix_poe_over_raw": ratio("mass_matrix_poe_us", "crba_pinocchio_raw_us"),
        "gravity_poe_over_raw": ratio("gravity_poe_us", "gravity_pinocchio_raw_us"),
        "gravity_poe_over_pinocchio": ratio("gravity_poe_us", "gravity_pinocchio_us"),
        "id_batch_pinocchio_over_rnea_in_parallel": ratio("id_batch_pinocchio_us_per_sample",
                                                          "rnea_in_parallel_us_per_sample"),
        "id_batch_poe_over_rnea_in_parallel": ratio("id_batch_poe_us_per_sample", "rnea_in_parallel_us_per_sample"),
        "id_batch_pinocchio_spline_over_rnea_in_parallel": ratio("id_batch_pinocchio_spline_us_per_sample",
                                                                 "rnea_in_parallel_us_per_sample"),
        "id_batch_poe_spline_over_rnea_in_parallel": ratio("id_batch_poe_spline_us_per_sample",
                                                           "rnea_in_parallel_us_per_sample"),
        "ik_closed_form_single_over_batch": ratio("ik_closed_form_us_per_pose", "ik_closed_form_batch_us_per_pose"),
        "ik_closed_form_over_rtb_ik_LM": ratio("ik_closed_form_us_per_pose", "rtb_ik_LM_us_per_pose"),
        "rtb_ik_LM_over_ik_closed_form_batch": ratio("rtb_ik_LM_us_per_pose", "ik_closed_form_batch_us_per_pose"),
        "ik_iterative_over_rtb_ik_LM": ratio("ik_iterative_us_per_pose", "rtb_ik_LM_us_per_pose"),
        "ik_closed_form_over_rtb_ik_LM_default_tol": ratio("ik_closed_form_us_per_pose",
                                                           "rtb_ik_LM_default_tol_us_per_pose"),
        "rtb_ik_LM_default_tol_over_ik_closed_form_batch": ratio("rtb_ik_LM_default_tol_us_per_pose",
                                                                 "ik_closed_form_batch_us_per_pose"),
        "ik_iterative_over_rtb_ik_LM_default_tol": ratio("ik_iterative_us_per_pose",
                                                         "rtb_ik_LM_default_tol_us_per_pose"),
        "rtb_rne_over_pinocchio_simplified": ratio("rtb_rne_us", "rnea_pinocchio_simplified_us"),
        "rtb_rne_over_pinocchio_simplified_raw": ratio("rtb_rne_us", "rnea_pinocchio_simplified_raw_us"),
        "rtb_rne_batch_over_rnea_in_parallel_simplified": ratio("rtb_rne_batch_us_per_sample",
                                                                "rnea_in_parallel_simplified_us_per_sample"),
        "rne_poe_over_rtb_rne": ratio("rne_poe_us", "rtb_rne_us"),
        "id_batch_poe_over_rtb_rne_batch": ratio("id_batch_poe_us_per_sample", "rtb_rne_batch_us_per_sample"),
    }
    return {k: v for k, v in ratios.items() if v is not None}


def single_call_ratio_key(wrapper: str, ratios: dict) -> str:
    """The ratio that judges a single call: the paired one where measured, else the medians'."""
    paired = f"{wrapper[:-3]}_wrapper_over_raw_paired"
    return paired if paired in ratios else f"{wrapper[:-3]}_wrapper_over_raw"


def targets_met(ratios: dict) -> dict:
    """Each target (text -> ratio key, value, limit, met; met None where the ratio was not measured)."""
    specs = [(f"PsmModel single call <= {SINGLE_CALL_TARGET:g} x the bare pin call: {name}",
              single_call_ratio_key(wrapper, ratios), "<=", SINGLE_CALL_TARGET)
             for name, _, wrapper, _ in SINGLE_CALLS]
    specs += [
        ("psm-id pinocchio <= 1.5 x rneaInParallel (2 threads) per sample",
         "id_batch_pinocchio_over_rnea_in_parallel", "<=", 1.5),
        ("psm-id poe <= 5 x rneaInParallel (2 threads) per sample",
         "id_batch_poe_over_rnea_in_parallel", "<=", 5.0),
        ("closed-form IK, single pose <= ik_LM per pose", "ik_closed_form_over_rtb_ik_LM", "<=", 1.0),
        ("closed-form IK batched (1000 poses) >= 50 x faster than ik_LM per pose",
         "rtb_ik_LM_over_ik_closed_form_batch", ">=", 50.0),
        ("iterative IK within 10 x of ik_LM per pose", "ik_iterative_over_rtb_ik_LM", "<=", 10.0),
    ]
    targets = {}
    for text, key, sense, limit in specs:
        value = ratios.get(key)
        met = None if value is None else (value <= limit if sense == "<=" else value >= limit)
        targets[text] = {"ratio": key, "value": value, "limit": f"{sense} {limit:g}", "met": met}
    return targets


# ---------------------------------------------------------------------------------- excite
def run_excite(progress: Progress) -> dict:
    """One excitation design with psm-identify excite's defaults: wall and CPU time [s], its figures."""
    from psm_model.identification.excite import design_excitation

    progress.update("bench: designing an excitation (psm-identify excite's defaults)")
    wall, cpu = time.perf_counter(), time.process_time()
    excitation = design_excitation()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    progress.close()
    return {"wall_s": round(wall, 2), "cpu_s": round(cpu, 2), "target_wall_s": 60.0, "met": wall < 60.0,
            "iterations": len(excitation.history) - 1, "condition_number": excitation.conditioning.condition,
            "start_condition_number": excitation.start.condition}


# ---------------------------------------------------------------------------------- scaling
def run_scaling(sizes: Sizes, progress: Progress) -> dict:
    """psm-ik and psm-id cost against trajectory length, through the library and the programs."""
    psm: Any = load_model("full", params="rbe501")
    backends = {"pinocchio": psm, "poe": PoeModel.from_urdf(psm.urdf_path, gravity=psm.gravity)}
    rows = []

    # warm-up of every library call on a small problem (first-call costs are not per-sample costs)
    path = trajectory.crown(samples=50)
    ik.solve_path(psm, path)
    ik.solve_path(psm, path, method="iterative")
    t, Q = joint_trajectory(psm, 50)
    for backend in backends.values():
        effort_profile(backend, t, Q)
    with tempfile.TemporaryDirectory(prefix="psm-bench-") as name:
        folder = Path(name)
        for n in sizes.scaling:
            rows.append(scaling_row(n, sizes, psm, backends, folder, progress))
        # interpreter start and imports: the programs' fixed cost
        startup = [sys.executable, "-c", "import psm_model.cli.id, psm_model.cli.ik, psm_model.backends.pinocchio"]
        fixed = median_time(lambda: subprocess.run(startup, check=True), sizes.scaling_repeats)
    progress.close()
    return {"rows": rows, "python_and_imports_s": fixed,
            "ik_path": "crown (default preset, quintic timing) with N samples",
            "id_trajectory": "the closed-form IK of that crown, jaw 0; rates from the spline unless 'rates_given'",
            "programs": "wall time of `python -m psm_model.cli.ik crown --samples N -o j.csv` and "
                        "`python -m psm_model.cli.id j.csv -o tau.csv`, interpreter start and CSV I/O included"}


def scaling_row(n: int, sizes: Sizes, psm, backends: dict, folder: Path, progress: Progress) -> dict:
    """One row of :func:`run_scaling`: an n-sample crown through the library and the programs [s per run]."""
    repeats = sizes.scaling_repeats if n <= 10_000 else max(1, sizes.scaling_repeats - 2)
    program_repeats = max(1, sizes.scaling_repeats - 2)
    row: dict[str, float] = {"samples": n}
    progress.update(f"bench --scaling: {n} samples, library")
    path = trajectory.crown(samples=n)
    row["ik_closed_form_s"] = median_time(lambda path=path: ik.solve_path(psm, path), repeats, warmup=1)
    row["ik_iterative_s"] = median_time(lambda path=path: ik.solve_path(psm, path, method="iterative"), repeats,
                                        warmup=1 if n < 100_000 else 0)
    t, Q = joint_trajectory(psm, n)
    for name, backend in backends.items():
        row[f"id_{name}_s"] = median_time(lambda backend=backend, t=t, Q=Q: effort_profile(backend, t, Q),
                                          repeats, warmup=3)
    V, A = spline_rates(t, Q)
    row["spline_rates_s"] = median_time(lambda t=t, Q=Q: spline_rates(t, Q), repeats, warmup=1)
    for name, backend in backends.items():
        row[f"id_{name}_rates_given_s"] = median_time(
            lambda backend=backend, t=t, Q=Q, V=V, A=A: effort_profile(backend, t, Q, V, A), repeats, warmup=3)
    # a recording's CSV: t and 21 columns of %.17g numbers (a joint log's width), read back
    wide = folder / f"wide_{n}.csv"
    wide.write_text(format_rows(["t"] + [f"c{k}" for k in range(21)], np.column_stack([t, Q, Q, Q])))
    row["csv_read_22_columns_s"] = median_time(lambda wide=wide: read_table(wide, ("t",), allow_extra=True), repeats)
    progress.update(f"bench --scaling: {n} samples, programs")
    joints = folder / f"joints_{n}.csv"
    efforts = folder / f"efforts_{n}.csv"
    programs = {
        "psm_ik_program_s": [sys.executable, "-m", "psm_model.cli.ik", "crown", "--samples", str(n),
                             "-o", str(joints)],
        "psm_id_program_s": [sys.executable, "-m", "psm_model.cli.id", str(joints), "-o", str(efforts)],
        "psm_id_poe_program_s": [sys.executable, "-m", "psm_model.cli.id", str(joints), "--backend", "poe",
                                 "-o", str(efforts)],
    }
    for key, command in programs.items():
        def run(command=command):
            done = subprocess.run(command, capture_output=True, text=True)
            if done.returncode != 0:
                raise RuntimeError(f"{' '.join(command)} failed: {done.stderr.strip()}")
        row[key] = median_time(run, program_repeats)
    return row


def median_time(function, repeats: int, warmup: int = 0) -> float:
    """The median wall time [s] of ``repeats`` calls of ``function()``, after ``warmup`` untimed ones."""
    # no pause between the calls: rneaInParallel's worker threads would fall asleep and take
    # milliseconds to wake on a busy machine (psm-id pays that once; the programs' times show it)
    gc.collect()
    for _ in range(warmup):
        function()
    times = []
    for _ in range(repeats):
        started = time.perf_counter()
        function()
        times.append(time.perf_counter() - started)
    return statistics.median(times)


def failed_checks(checks: dict) -> list[str]:
    """The checks above their tolerance in :data:`CHECK_TOLERANCES` (pairs: both parts checked)."""
    failed = []
    for key, tolerance in CHECK_TOLERANCES.items():
        if key not in checks:
            continue
        values = checks[key] if isinstance(checks[key], (tuple, list)) else (checks[key],)
        if not all(math.isfinite(value) and value <= tolerance for value in values):
            failed.append(f"{key} = {checks[key]} (tolerance {tolerance:g})")
    return failed

