#!/usr/bin/env python
"""Recompute the worst errors of the project's main cross-checks and print them as markdown.

Usage: ``python scripts/validation_report.py [--samples N] [--seed S]``.

Every figure is recomputed here from seeded random states through the public API
(``psm_model.load_model``, ``PoeModel``, ``ik.solve_path``, ``inverse_dynamics``,
``simulate_tracking``) against the same independent references the tests use, imported from
``tests/``: the modified-DH table (``tests/dh_reference.py``), the mimic-free tree reduced by a
G parsed from the URDF's XML, ``G^T rnea_full(G q + b, G v, G a)``
(``tests/reduced_reference.py``), and the example-robot-data robots in Pinocchio
(``tests/poe/support.py``). The tolerance printed beside each figure is the one the named test
asserts, measured the same way (absolute unless the column says how it is scaled). Rows marked
"> bound" are the Pinocchio mimic gaps: the raw call must still be wrong for its workaround
to be needed.

``--samples N`` (default 200) sets the random states per dynamics comparison; the IK uses
10 N random poses per variant (2000 by default). The simulations (2 s sinusoids, the 5-10 s
``psm-ik`` paths at 1 ms steps) do not depend on N. A run with the defaults takes about
10 s on two cores.

Output: the tables on stdout, then a line saying whether every figure is within its bound.
Exit codes: 0 when every figure is within its bound, 1 when one is not, 2 for a bad option.
"""

from __future__ import annotations

import argparse
import logging
import platform
import sys
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

REPO_ROOT = Path(__file__).resolve().parents[1]
TESTS = REPO_ROOT / "tests"
OFFICIAL_URDF = REPO_ROOT.parent / "shared" / "reference" / "dvrk_model_PSM1_400006.urdf"
PROGRAM = "validation_report.py"
VARIANTS = [(model, tool) for model in ("full", "simplified") for tool in ("400006", "420006")]
FRAMES = ("tool_tip_link", "wrist_yaw_link", "insertion_link", "yaw_link")
REFERENCES = ("LOCAL", "WORLD", "LOCAL_WORLD_ALIGNED")
FD_STEP = 1e-6


@dataclass
class Row:
    """One cross-check: what, against what, the test that asserts it, its bound, the figure."""

    quantity: str
    against: str
    where: str
    bound: float | None
    measured: float | None
    scale: str = ""        # how the error is measured when not absolute
    kind: str = "max"      # "max": measured <= bound; "min": measured > bound; "skip": not run
    note: str = ""         # why a row was skipped

    @property
    def ok(self) -> bool:
        if self.kind == "skip":
            return True
        if self.measured is None or not np.isfinite(self.measured):
            return False
        return self.measured <= self.bound if self.kind == "max" else self.measured > self.bound

    def cells(self) -> list[str]:
        sign = ">" if self.kind == "min" else "<="
        tolerance = f"{sign} {number(self.bound)}" + (f" ({self.scale})" if self.scale else "")
        figure = "skipped: " + self.note if self.kind == "skip" else number(self.measured)
        cells = [self.quantity, self.against, f"`{self.where}`", tolerance, figure]
        return [cell.replace("|", "\\|") for cell in cells]


def number(x: float) -> str:
    """A figure for the tables: 0, 0.033, 48, 3.5e-16, 1e-9."""
    if x == 0:
        return "0"
    if not np.isfinite(x):
        return str(x)
    if 1e-2 <= abs(x) < 1e3:
        return f"{x:.3g}"
    mantissa, exponent = f"{x:.1e}".split("e")
    mantissa = mantissa[:-2] if mantissa.endswith(".0") else mantissa
    return f"{mantissa}e{int(exponent)}"


def worst(actual, expected) -> float:
    """Largest absolute difference."""
    return float(np.max(np.abs(np.asarray(actual, dtype=float) - np.asarray(expected, dtype=float))))


def worst_relative_one(actual, expected) -> float:
    """Largest |a - e| / (1 + |e|): within t exactly when |a - e| <= t + t |e| (atol = rtol = t)."""
    expected = np.asarray(expected, dtype=float)
    return float(np.max(np.abs(np.asarray(actual) - expected) / (1.0 + np.abs(expected))))


def worst_scaled(actual, expected) -> float:
    """Largest |a - e| / max(1, max |e|) per sample (first index), the poe tests' measure."""
    actual = np.asarray(actual, dtype=float)
    expected = np.asarray(expected, dtype=float)
    out = 0.0
    for a_k, e_k in zip(actual, expected):
        out = max(out, float(np.max(np.abs(a_k - e_k))) / max(1.0, float(np.max(np.abs(e_k)))))
    return out


def log_so3(R: np.ndarray) -> np.ndarray:
    """Rotation vector of a rotation matrix (for small finite-difference rotations)."""
    angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    axis_times_sin = 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return axis_times_sin if angle < 1e-12 else axis_times_sin * angle / np.sin(angle)


class Context:
    """Seeded generator, cached models, and the sample counts."""

    def __init__(self, samples: int, seed: int):
        self.samples = samples
        self.seed = seed
        self._models = {}
        self._poe = {}

    def rng(self, name: str) -> np.random.Generator:
        """A generator per section, so that sections do not change each other's states."""
        import zlib

        return np.random.default_rng([self.seed, zlib.crc32(name.encode())])

    def psm(self, model: str, tool: str = "400006"):
        import psm_model

        key = (model, tool)
        if key not in self._models:
            self._models[key] = psm_model.load_model(model, tool)
        return self._models[key]

    def poe(self, model: str, tool: str = "400006"):
        from psm_model import PoeModel

        key = (model, tool)
        if key not in self._poe:
            self._poe[key] = PoeModel.from_variant(model=model, tool=tool)
        return self._poe[key]


# ---------------------------------------------------------------------------------------- 1
def urdf_kinematics(ctx: Context) -> list[Row]:
    import yourdfpy
    from dh_reference import DH_LINKS, TIP_HOME_POSITION, TIP_HOME_ROTATION, TOOL_SHAFT, dh_frames

    from psm_model import PsmModel

    rng = ctx.rng("urdf")
    n = ctx.samples
    tip = frames = zero = 0.0
    for model, tool in VARIANTS:
        psm = ctx.psm(model, tool)
        q = psm.random_configuration(rng, n)
        expected = np.array([dh_frames(qk, tool) for qk in q])
        tip = max(tip, worst(psm.forward_kinematics(q), expected[:, -1]))
        for i, link in enumerate(DH_LINKS):
            if link in psm.link_names:
                frames = max(frames, worst(psm.forward_kinematics(q, link), expected[:, i]))
        home = psm.forward_kinematics(np.zeros(7))
        position = TIP_HOME_POSITION - [0.0, 0.0, TOOL_SHAFT[tool] - TOOL_SHAFT["400006"]]
        zero = max(zero, worst(home[:3, :3], TIP_HOME_ROTATION), worst(home[:3, 3], position))
    shared = 0.0
    for tool in ("400006", "420006"):
        full, simple = ctx.psm("full", tool), ctx.psm("simplified", tool)
        q = full.random_configuration(rng, n)
        for link in sorted(set(full.link_names) & set(simple.link_names)):
            shared = max(shared, worst(full.forward_kinematics(q, link), simple.forward_kinematics(q, link)))
    yourdfpy_dh = yourdfpy_pin = 0.0
    for model, tool in VARIANTS:
        psm = ctx.psm(model, tool)
        robot = yourdfpy.URDF.load(str(psm.urdf_path), load_meshes=False, build_collision_scene_graph=False)
        for qk in psm.random_configuration(rng, max(5, n // 4)):
            robot.update_cfg(qk)
            yourdfpy_dh = max(yourdfpy_dh, worst(robot.get_transform("tool_tip_link", "rcm_link"),
                                                 dh_frames(qk, tool)[-1]))
            for link, pose in psm.frame_placements(qk).items():
                yourdfpy_pin = max(yourdfpy_pin, worst(robot.get_transform(link, "rcm_link"), pose))
    rows = [
        Row("tip pose, 4 variants", "modified-DH table", "description/test_variants_dh.py::"
            "test_tip_equals_dh_table_at_random_joints", 1e-9, tip),
        Row("DH link frames 1-6 and tip, 4 variants", "modified-DH table",
            "description/test_variants_dh.py::test_every_dh_link_frame_equals_the_table", 1e-9, frames),
        Row("tip pose at q = 0", "dVRK home pose (facts file)", "description/test_variants_dh.py::test_zero_pose",
            1e-12, zero),
        Row("every shared link, full vs simplified", "each other (both tools)",
            "description/test_variants_dh.py::test_full_and_simplified_agree_on_every_shared_link", 1e-9, shared),
        Row("tip pose by yourdfpy, 4 variants", "modified-DH table",
            "description/test_render.py::test_yourdfpy_loads_every_variant_and_agrees_with_dh", 1e-9, yourdfpy_dh),
        Row("every link pose, yourdfpy vs Pinocchio, 4 variants", "each other",
            "viewer/test_geometry.py::test_placements_equal_yourdfpy_forward_kinematics (visual poses)", 1e-12,
            yourdfpy_pin),
    ]
    where = "description/test_official.py::test_official_tip_equals_ours"
    if OFFICIAL_URDF.is_file():
        official = PsmModel.from_urdf(OFFICIAL_URDF, prefix="PSM1_")
        full = ctx.psm("full")
        q = official.random_configuration(rng, n)
        theirs = np.linalg.inv(official.forward_kinematics(q, "RCM_link")) @ official.forward_kinematics(q)
        rows.append(Row("official dVRK URDF: rcm -> tip", "our full model", where, 1e-5,
                        worst(theirs, full.forward_kinematics(q))))
        rows.append(Row("official dVRK URDF: rcm -> tip", "modified-DH table", where, 1e-5,
                        worst(theirs, np.array([dh_frames(qk)[-1] for qk in q]))))
    else:
        for against in ("our full model", "modified-DH table"):
            rows.append(Row("official dVRK URDF: rcm -> tip", against, where, 1e-5, None, kind="skip",
                            note=f"{OFFICIAL_URDF} absent"))
    return rows


# ---------------------------------------------------------------------------------------- 2
def mimic_model(ctx: Context) -> list[Row]:
    import pinocchio as pin
    from reduced_reference import ReducedReference

    rng = ctx.rng("mimic")
    n = ctx.samples
    few = max(3, n // 20)
    err = dict.fromkeys(["rnea", "M", "C", "J", "fk", "ke", "columns", "g", "h", "fd", "fd_tau", "J_fd", "dJ_fd",
                         "grad", "skew", "crba_raw", "crba_fix", "cor_raw", "cor_fix", "dJ_raw", "dJ_fix",
                         "fd_ref"], 0.0)
    refused = {"aba": True, "kinetic energy": True}
    zero = np.zeros(7)
    for model in ("full", "simplified"):
        psm = ctx.psm(model)
        ref = ReducedReference(psm.urdf_path, psm.joint_names)
        q = psm.random_configuration(rng, n)
        v = rng.normal(scale=1.0, size=(n, 7))
        a = rng.normal(scale=2.0, size=(n, 7))
        for k in range(n):
            err["rnea"] = max(err["rnea"], worst(psm.rnea(q[k], v[k], a[k]), ref.rnea(q[k], v[k], a[k])))
            err["M"] = max(err["M"], worst(psm.mass_matrix(q[k]), ref.mass_matrix(q[k])))
            err["C"] = max(err["C"], worst(psm.coriolis_matrix(q[k], v[k]), ref.coriolis_matrix(q[k], v[k])))
            err["ke"] = max(err["ke"], worst_relative_one(psm.kinetic_energy(q[k], v[k]),
                                                          ref.kinetic_energy(q[k], v[k])))
            g = psm.gravity_torque(q[k])
            err["g"] = max(err["g"], worst(g, psm.rnea(q[k], zero, zero)))
            err["h"] = max(err["h"], worst(psm.nonlinear_effects(q[k], v[k]), psm.rnea(q[k], v[k], zero)))
            tau = psm.rnea(q[k], v[k], a[k])
            err["fd"] = max(err["fd"], worst_relative_one(psm.forward_dynamics(q[k], v[k], tau), a[k]))
            a_fd = psm.forward_dynamics(q[k], v[k], tau + 1.0)
            err["fd_tau"] = max(err["fd_tau"], worst(psm.rnea(q[k], v[k], a_fd), tau + 1.0))
            err["fd_ref"] = max(err["fd_ref"], worst(ref.rnea(q[k], v[k], a_fd), tau + 1.0))
        for k in range(few):
            for frame in FRAMES:
                for reference in REFERENCES:
                    err["J"] = max(err["J"], worst(psm.frame_jacobian(q[k], frame, reference),
                                                   ref.frame_jacobian(q[k], frame,
                                                                      getattr(pin.ReferenceFrame, reference))))
            M_dot = (psm.mass_matrix(q[k] + FD_STEP * v[k]) - psm.mass_matrix(q[k] - FD_STEP * v[k])) / (2 * FD_STEP)
            N = M_dot - 2 * psm.coriolis_matrix(q[k], v[k])
            err["skew"] = max(err["skew"], worst(N, -N.T))
            g = psm.gravity_torque(q[k])
            columns = np.array([psm.rnea(q[k], zero, e) - g for e in np.eye(7)]).T
            err["columns"] = max(err["columns"], worst(psm.mass_matrix(q[k]), columns))
            # finite differences: J from FK, dJ/dt from J
            for frame in FRAMES:
                numeric = np.zeros((6, 7))
                for i, e in enumerate(np.eye(7)):
                    plus = psm.forward_kinematics(q[k] + FD_STEP * e, frame)
                    minus = psm.forward_kinematics(q[k] - FD_STEP * e, frame)
                    numeric[:3, i] = (plus[:3, 3] - minus[:3, 3]) / (2 * FD_STEP)
                    numeric[3:, i] = log_so3(plus[:3, :3] @ minus[:3, :3].T) / (2 * FD_STEP)
                err["J_fd"] = max(err["J_fd"], worst(psm.frame_jacobian(q[k], frame, "LOCAL_WORLD_ALIGNED"), numeric))
                for reference in REFERENCES:
                    dJ = (psm.frame_jacobian(q[k] + FD_STEP * v[k], frame, reference)
                          - psm.frame_jacobian(q[k] - FD_STEP * v[k], frame, reference)) / (2 * FD_STEP)
                    err["dJ_fd"] = max(err["dJ_fd"],
                                       worst(psm.frame_jacobian_time_variation(q[k], v[k], frame, reference), dJ))
        if model == "full":
            for link in psm.link_names:
                for k in range(few):
                    err["fk"] = max(err["fk"], worst(psm.forward_kinematics(q[k], link), ref.frame_pose(q[k], link)))
            mass, gravity = psm.total_mass(), psm.gravity
            data = psm.model.createData()

            def potential(x):
                return -mass * float(gravity @ pin.centerOfMass(psm.model, data, x))

            for k in range(few):
                numeric = np.array([(potential(q[k] + FD_STEP * e) - potential(q[k] - FD_STEP * e)) / (2 * FD_STEP)
                                    for e in np.eye(7)])
                err["grad"] = max(err["grad"], worst(psm.gravity_torque(q[k]), numeric))
            # the gaps: raw Pinocchio calls on the mimic model against the references
            raw, crba_data = psm.model.createData(), psm.model.createData()
            fid = psm.frame_id("tool_tip_link")
            for k in range(few):
                expected = ref.mass_matrix(q[k])
                pin.crba(psm.model, crba_data, q[k])
                default = pin.crba(psm.model, crba_data, q[k])  # a second call on the same Data, as in a loop
                default = np.triu(default) + np.triu(default, 1).T
                err["crba_raw"] = max(err["crba_raw"], worst(default, expected))
                err["crba_fix"] = max(err["crba_fix"], worst(psm.mass_matrix(q[k]), expected))
                h, g = psm.nonlinear_effects(q[k], v[k]), psm.gravity_torque(q[k])
                C_raw = pin.computeCoriolisMatrix(psm.model, raw, q[k], v[k])
                err["cor_raw"] = max(err["cor_raw"], worst(C_raw @ v[k] + g, h))
                err["cor_fix"] = max(err["cor_fix"], worst(psm.coriolis_matrix(q[k], v[k]) @ v[k] + g, h))
                for reference in ("LOCAL", "LOCAL_WORLD_ALIGNED"):
                    dJ = (psm.frame_jacobian(q[k] + FD_STEP * v[k], "tool_tip_link", reference)
                          - psm.frame_jacobian(q[k] - FD_STEP * v[k], "tool_tip_link", reference)) / (2 * FD_STEP)
                    pin.computeJointJacobiansTimeVariation(psm.model, raw, q[k], v[k])
                    pin.updateFramePlacements(psm.model, raw)
                    dJ_raw = pin.getFrameJacobianTimeVariation(psm.model, raw, fid,
                                                               getattr(pin.ReferenceFrame, reference))
                    err["dJ_raw"] = max(err["dJ_raw"], worst(dJ_raw, dJ))
                    err["dJ_fix"] = max(err["dJ_fix"], worst(
                        psm.frame_jacobian_time_variation(q[k], v[k], "tool_tip_link", reference), dJ))
            for name, call in (("aba", lambda: pin.aba(psm.model, raw, q[0], v[0], a[0])),
                               ("kinetic energy", lambda: pin.computeKineticEnergy(psm.model, raw, q[0], v[0]))):
                try:
                    call()
                    refused[name] = False
                except RuntimeError:
                    pass
    reduced = "G^T (mimic-free tree) G"
    rows = [
        Row("rnea, full and simplified", "G^T rnea_full(G q + b, G v, G a)",
            "test_model.py::test_rnea_equals_the_reduced_full_tree", 1e-10, err["rnea"]),
        Row("mass matrix (crba, WORLD convention)", reduced,
            "test_model.py::test_mass_matrix_positive_definite_and_reduced", 1e-10, err["M"]),
        Row("Coriolis matrix", reduced, "test_model.py::test_coriolis_matrix", 1e-10, err["C"]),
        Row("dM/dt - 2 C: skew-symmetric (dM/dt by central differences)", "its negated transpose",
            "test_model.py::test_coriolis_matrix", 1e-6, err["skew"]),
        Row("frame Jacobians, 4 frames x LOCAL / WORLD / LOCAL_WORLD_ALIGNED", "J_full G",
            "test_model.py::test_frame_jacobian_equals_the_reduced_full_tree", 1e-12, err["J"]),
        Row("FK of every link (full)", "mimic-free tree at G q + b",
            "test_model.py::test_forward_kinematics_batch_and_every_frame", 1e-12, err["fk"]),
        Row("kinetic energy", "computeKineticEnergy on the mimic-free tree",
            "test_model.py::test_kinetic_energy_equals_the_full_tree", 1e-12, err["ke"], "over 1 + |ref|"),
        Row("M e_i", "rnea(q, 0, e_i) - g", "test_model.py::test_mass_matrix_columns_are_rnea_accelerations",
            1e-12, err["columns"]),
        Row("g, h", "rnea(q, 0, 0), rnea(q, v, 0)", "test_model.py::test_gravity_and_nonlinear_effects_are_rnea",
            1e-12, max(err["g"], err["h"])),
        Row("g", "central differences of the potential energy (pin.centerOfMass)",
            "test_model.py::test_gravity_torque_is_the_gradient_of_potential_energy", 1e-7, err["grad"]),
        Row("forward_dynamics(q, v, rnea(q, v, a))", "a", "test_model.py::test_forward_dynamics_inverts_rnea",
            1e-8, err["fd"], "over 1 + |a|"),
        Row("rnea(q, v, forward_dynamics(q, v, tau))", "tau", "test_model.py::test_forward_dynamics_inverts_rnea",
            1e-9, err["fd_tau"]),
        Row("frame Jacobian, LOCAL_WORLD_ALIGNED, 4 frames", "central differences of FK (step 1e-6)",
            "test_model.py::test_frame_jacobian_equals_finite_differences_of_fk", 1e-8, err["J_fd"]),
        Row("dJ/dt, 3 reference frames, 4 frames", "central differences of J along v",
            "test_model.py::test_jacobian_time_variation_equals_finite_differences", 1e-8, err["dJ_fd"]),
        Row("gap 1: default-convention crba, repeated calls on one Data", reduced,
            "test_mimic.py::test_gap_crba_default_convention", 1e-3, err["crba_raw"], kind="min"),
        Row("gap 1 workaround: PsmModel.mass_matrix", reduced,
            "test_mimic.py::test_gap_crba_default_convention", 1e-10, err["crba_fix"]),
        Row("gap 2: computeCoriolisMatrix, C v + g", "h", "test_mimic.py::test_gap_coriolis_matrix", 1e-3,
            err["cor_raw"], kind="min"),
        Row("gap 2 workaround: PsmModel.coriolis_matrix, C v + g", "h", "test_mimic.py::test_gap_coriolis_matrix",
            1e-10, err["cor_fix"]),
        Row("gap 3: getFrameJacobianTimeVariation, LOCAL and LOCAL_WORLD_ALIGNED, tip",
            "central differences of J", "test_mimic.py::test_gap_frame_jacobian_time_variation", 1e-3,
            err["dJ_raw"], kind="min"),
        Row("gap 3 workaround: PsmModel.frame_jacobian_time_variation", "central differences of J",
            "test_mimic.py::test_gap_frame_jacobian_time_variation", 1e-8, err["dJ_fix"]),
        Row("gap 4 workaround: PsmModel.forward_dynamics (aba refused: "
            f"{'yes' if refused['aba'] else 'NO'}), rnea at its answer", "tau, on the mimic-free tree",
            "test_mimic.py::test_gap_aba_refuses_mimic_models_forward_dynamics_works", 1e-9,
            err["fd_ref"] if refused["aba"] else float("nan")),
    ]
    if not refused["kinetic energy"]:
        rows.append(Row("gap 4: computeKineticEnergy accepts mimic models now", "", "test_mimic.py::"
                        "test_gap_kinetic_energy_refused_but_provided", 0.0, float("nan")))
    return rows


# ---------------------------------------------------------------------------------------- 3
def poe_vs_pinocchio(ctx: Context) -> list[Row]:
    from poe.support import ROBOTS, robot_pair

    from psm_model import PoeModel, PsmModel
    from psm_model.poe import lie

    rng = ctx.rng("poe")
    n = max(2, ctx.samples // 4)
    err = dict.fromkeys(["fk", "J", "rnea", "M", "g", "h", "fd", "batch", "robot_fk", "robot_J", "robot_rnea",
                         "robot_M", "robot_gh", "robot_fd", "official"], 0.0)
    for model, tool in VARIANTS:
        poe, psm = ctx.poe(model, tool), ctx.psm(model, tool)
        q = poe.random_configuration(rng, n)
        v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
        for link in poe.link_names:
            err["fk"] = max(err["fk"], worst_scaled(poe.forward_kinematics(q, link), psm.forward_kinematics(q, link)))
            for reference in REFERENCES:
                J = poe.frame_jacobian(q, link, reference)
                err["J"] = max(err["J"], worst_scaled(J, [psm.frame_jacobian(qk, link, reference) for qk in q]))
        tau = poe.rnea(q, v, a)
        err["rnea"] = max(err["rnea"], worst_scaled(tau, [psm.rnea(*s) for s in zip(q, v, a)]))
        err["M"] = max(err["M"], worst_scaled(poe.mass_matrix(q), [psm.mass_matrix(qk) for qk in q]))
        err["g"] = max(err["g"], worst_scaled(poe.gravity_torque(q), [psm.gravity_torque(qk) for qk in q]))
        err["h"] = max(err["h"], worst_scaled(poe.nonlinear_effects(q, v),
                                              [psm.nonlinear_effects(*s) for s in zip(q, v)]))
        tau2 = tau + rng.normal(size=tau.shape)
        err["fd"] = max(err["fd"], worst_scaled(poe.forward_dynamics(q, v, tau2),
                                                [psm.forward_dynamics(*s) for s in zip(q, v, tau2)]))
    poe, psm = ctx.poe("full"), ctx.psm("full")
    q = poe.random_configuration(rng, 10 * ctx.samples)
    v, a = 2.0 * rng.normal(size=q.shape), 10.0 * rng.normal(size=q.shape)
    expected = psm.rnea_batch(q, v, a)
    scale = np.maximum(np.abs(expected).max(axis=1, keepdims=True), 1e-3)
    err["batch"] = float(np.max(np.abs(poe.rnea(q, v, a) - expected) / scale))
    for robot in sorted(ROBOTS):
        poe_r, reference = robot_pair(robot)
        q = poe_r.random_configuration(rng, max(2, ctx.samples // 50))
        v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
        for link in reference.body_frames:
            T = poe_r.forward_kinematics(q, link)
            err["robot_fk"] = max(err["robot_fk"], worst_scaled(T, [reference.frame_placement(qk, link) for qk in q]))
            J_s, J_b = poe_r.space_jacobian(q, link), poe_r.body_jacobian(q, link)
            import pinocchio as pin

            err["robot_J"] = max(
                err["robot_J"],
                worst_scaled(lie.swap_jacobian_rows(J_s),
                             [reference.frame_jacobian(qk, link, pin.ReferenceFrame.WORLD) for qk in q]),
                worst_scaled(lie.swap_jacobian_rows(J_b),
                             [reference.frame_jacobian(qk, link, pin.ReferenceFrame.LOCAL) for qk in q]))
        tau = poe_r.rnea(q, v, a)
        err["robot_rnea"] = max(err["robot_rnea"], worst_scaled(tau, [reference.rnea(*s) for s in zip(q, v, a)]))
        err["robot_M"] = max(err["robot_M"], worst_scaled(poe_r.mass_matrix(q), [reference.mass_matrix(x) for x in q]))
        err["robot_gh"] = max(err["robot_gh"],
                              worst_scaled(poe_r.gravity_torque(q), [reference.gravity_torque(x) for x in q]),
                              worst_scaled(poe_r.nonlinear_effects(q, v),
                                           [reference.nonlinear_effects(*s) for s in zip(q, v)]))
        err["robot_fd"] = max(err["robot_fd"], worst_scaled(poe_r.forward_dynamics(q, v, tau),
                                                            [reference.forward_dynamics(*s) for s in zip(q, v, tau)]))
    scaled = "over max(1, max |ref|) per sample"
    psm_test, robot_test = "poe/test_kinematics.py::", "poe/test_dynamics.py::"
    rows = [
        Row("FK of every link, 4 PSM variants", "Pinocchio (PsmModel)",
            psm_test + "test_every_psm_link_pose_matches_pinocchio", 1e-9, err["fk"], scaled),
        Row("frame Jacobians (J_s, J_b, [J_a; J_w]) of every link, 4 variants",
            "Pinocchio WORLD, LOCAL, LOCAL_WORLD_ALIGNED",
            psm_test + "test_psm_jacobians_match_pinocchio_frame_jacobians", 1e-9, err["J"], scaled),
        Row("RNEA, 4 variants", "Pinocchio rnea", robot_test + "test_psm_dynamics_match_pinocchio", 1e-9,
            err["rnea"], scaled),
        Row("mass matrix (sum J^T G J), 4 variants", "Pinocchio crba (WORLD)",
            robot_test + "test_psm_dynamics_match_pinocchio", 1e-9, err["M"], scaled),
        Row("g, 4 variants", "Pinocchio computeGeneralizedGravity",
            robot_test + "test_psm_dynamics_match_pinocchio", 1e-9, err["g"], scaled),
        Row("h, 4 variants", "Pinocchio nonLinearEffects", robot_test + "test_psm_dynamics_match_pinocchio",
            1e-9, err["h"], scaled),
        Row("forward dynamics, 4 variants", "PsmModel.forward_dynamics",
            robot_test + "test_psm_dynamics_match_pinocchio", 1e-9, err["fd"], scaled),
        Row("batched RNEA, 10 N states, v x 2, a x 10", "rneaInParallel",
            robot_test + "test_batched_rnea_on_the_full_psm_matches_pinocchio_to_1e_10", 1e-10, err["batch"],
            "over each sample's max |tau|"),
        Row("FK of every body, ur5 / panda / allegro / baxter", "Pinocchio",
            psm_test + "test_other_robots_kinematics_match_pinocchio", 1e-9, err["robot_fk"], scaled),
        Row("J_s, J_b of every body, 4 robots", "Pinocchio WORLD, LOCAL",
            psm_test + "test_other_robots_kinematics_match_pinocchio", 1e-9, err["robot_J"], scaled),
        Row("RNEA, 4 robots", "Pinocchio", robot_test + "test_other_robots_dynamics_match_pinocchio", 1e-9,
            err["robot_rnea"], scaled),
        Row("mass matrix, 4 robots", "Pinocchio crba (WORLD)",
            robot_test + "test_other_robots_dynamics_match_pinocchio", 1e-9, err["robot_M"], scaled),
        Row("g, h, 4 robots", "Pinocchio", robot_test + "test_other_robots_dynamics_match_pinocchio", 1e-9,
            err["robot_gh"], scaled),
        Row("forward dynamics, 4 robots", "solve with Pinocchio's M and h",
            robot_test + "test_other_robots_dynamics_match_pinocchio", 1e-9, err["robot_fd"], scaled),
    ]
    where = "poe/test_from_urdf.py::test_official_dvrk_urdf_with_continuous_mimics_matches_pinocchio"
    if OFFICIAL_URDF.is_file():
        poe_o = PoeModel.from_urdf(OFFICIAL_URDF, prefix="PSM1_")
        pin_o = PsmModel.from_urdf(OFFICIAL_URDF, prefix="PSM1_")
        q = pin_o.random_configuration(rng, max(2, ctx.samples // 20))
        for link in pin_o.link_names:
            err["official"] = max(err["official"], worst_scaled(poe_o.forward_kinematics(q, link),
                                                                pin_o.forward_kinematics(q, link)))
        err["official"] = max(err["official"], worst_scaled(
            poe_o.frame_jacobian(q, "PSM1_tool_tip_link", "WORLD"),
            [pin_o.frame_jacobian(qk, "PSM1_tool_tip_link", "WORLD") for qk in q]))
        rows.append(Row("official dVRK URDF: FK of every link, tip Jacobian", "Pinocchio", where, 1e-9,
                        err["official"], scaled))
    else:
        rows.append(Row("official dVRK URDF: FK of every link, tip Jacobian", "Pinocchio", where, 1e-9, None, scaled,
                        kind="skip", note=f"{OFFICIAL_URDF} absent"))
    return rows


def _rk4_power_balance(poe, rng, step=2e-4, steps=250) -> float:
    """Worst |dK/dt - v . (tau - g)| over max |power| along an RK4 run (as the test)."""
    q = poe.random_configuration(rng, 3)
    q = 0.5 * (q + 0.5 * (poe.lower_limits + poe.upper_limits))
    v = 0.5 * rng.normal(size=q.shape)
    amplitude = np.einsum("nii->ni", poe.mass_matrix(q)) * rng.uniform(0.5, 2.0, size=q.shape)
    phase = rng.uniform(0, 2 * np.pi, size=q.shape)

    def torque(t, x):
        return 0.9 * poe.gravity_torque(x) + amplitude * np.sin(3.0 * t + phase)

    def derivative(t, x, xd):
        return xd, poe.forward_dynamics(x, xd, torque(t, x))

    t, energies, powers = 0.0, [], []
    for _ in range(steps + 1):
        energies.append(poe.kinetic_energy(q, v))
        powers.append(np.einsum("ni,ni->n", v, torque(t, q) - poe.gravity_torque(q)))
        k1 = derivative(t, q, v)
        k2 = derivative(t + step / 2, q + step / 2 * k1[0], v + step / 2 * k1[1])
        k3 = derivative(t + step / 2, q + step / 2 * k2[0], v + step / 2 * k2[1])
        k4 = derivative(t + step, q + step * k3[0], v + step * k3[1])
        q = q + step / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
        v = v + step / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        t += step
    energies, powers = np.array(energies), np.array(powers)
    dK = (energies[2:] - energies[:-2]) / (2 * step)
    return worst(dK, powers[1:-1]) / float(np.max(np.abs(powers)))


def poe_identities(ctx: Context) -> list[Row]:
    from psm_model.poe import lie

    rng = ctx.rng("identities")
    n = max(2, ctx.samples // 10)
    err = dict.fromkeys(["eig", "sym", "cols", "Ma", "ke", "Cvg", "fd", "J_fd", "grad", "power"], 0.0)
    err["eig"] = np.inf
    for model, tool in (("full", "400006"), ("simplified", "420006")):
        poe = ctx.poe(model, tool)
        q = poe.random_configuration(rng, n)
        v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
        M = poe.mass_matrix(q)
        g = poe.gravity_torque(q)
        zeros = np.zeros_like(v)
        M_rne = np.stack([poe.rnea(q, zeros, np.broadcast_to(e, v.shape)) - g for e in np.eye(poe.nq)], axis=2)
        scale_M = max(1.0, float(np.abs(M).max()))
        err["eig"] = min(err["eig"], float(np.linalg.eigvalsh(M).min()))
        err["sym"] = max(err["sym"], worst(M_rne, np.swapaxes(M_rne, 1, 2)) / scale_M)
        err["cols"] = max(err["cols"], worst(M_rne, M) / scale_M)
        rne = poe.rnea(q, zeros, a) - g
        err["Ma"] = max(err["Ma"], worst(np.einsum("nij,nj->ni", M, a), rne) / max(1.0, float(np.abs(rne).max())))
        err["ke"] = max(err["ke"], worst(poe.kinetic_energy(q, v), 0.5 * np.einsum("ni,nij,nj->n", v, M, v)) / scale_M)
        err["Cvg"] = max(err["Cvg"], worst(poe.coriolis_torque(q, v) + g, poe.nonlinear_effects(q, v)))
        err["fd"] = max(err["fd"], worst(poe.forward_dynamics(q, v, poe.rnea(q, v, a)), a)
                        / max(1.0, float(np.abs(a).max())))
        grad = np.stack([(poe.potential_energy(q + FD_STEP * e) - poe.potential_energy(q - FD_STEP * e))
                         / (2 * FD_STEP) for e in np.eye(poe.nq)], axis=1)
        err["grad"] = max(err["grad"], worst(g, grad) / max(1.0, float(np.abs(g).max())))
        for link in ("tool_tip_link", "jaw_link", "insertion_link"):
            T = poe.forward_kinematics(q, link)
            T_inv = lie.inverse_transform(T)
            space, body = [], []
            for e in np.eye(poe.nq):
                plus = poe.forward_kinematics(q + FD_STEP * e, link)
                minus = poe.forward_kinematics(q - FD_STEP * e, link)
                space.append((lie.log_transform(plus @ T_inv) - lie.log_transform(minus @ T_inv)) / (2 * FD_STEP))
                body.append((lie.log_transform(T_inv @ plus) - lie.log_transform(T_inv @ minus)) / (2 * FD_STEP))
            err["J_fd"] = max(err["J_fd"], worst(poe.space_jacobian(q, link), np.stack(space, axis=-1)),
                              worst(poe.body_jacobian(q, link), np.stack(body, axis=-1)))
    for model in ("full", "simplified"):
        err["power"] = max(err["power"], _rk4_power_balance(ctx.poe(model), rng))
    where = "poe/test_dynamics.py::"
    over_M = "over max(1, max |M|)"
    return [
        Row("smallest eigenvalue of M (positive definite)", "0",
            where + "test_mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne", 0.0, err["eig"],
            "kg m^2", kind="min"),
        Row("M from RNE columns rnea(q, 0, e_j) - g: asymmetry", "its transpose",
            where + "test_mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne", 1e-12, err["sym"], over_M),
        Row("M from RNE columns", "composite-inertia M",
            where + "test_mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne", 1e-12, err["cols"], over_M),
        Row("M a", "rnea(q, 0, a) - g",
            where + "test_mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne", 1e-12, err["Ma"],
            "over max(1, max |ref|)"),
        Row("kinetic energy from body twists", "v^T M v / 2",
            where + "test_mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne", 1e-12, err["ke"], over_M),
        Row("C v + g", "h", where + "test_mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne", 1e-10,
            err["Cvg"]),
        Row("forward_dynamics(rnea(a))", "a",
            where + "test_mass_matrix_is_symmetric_positive_definite_and_agrees_with_rne", 1e-9, err["fd"],
            "over max(1, max |a|)"),
        Row("g", "central differences of the potential energy",
            where + "test_gravity_torque_is_the_gradient_of_potential_energy", 1e-7, err["grad"],
            "over max(1, max |g|)"),
        Row("J_s, J_b of tip, jaw, insertion links", "central differences of FK through the SE(3) log",
            "poe/test_kinematics.py::test_psm_tip_jacobians_match_finite_differences", 1e-8, err["J_fd"]),
        Row("power balance d/dt(v^T M v / 2) along RK4 (0.2 ms, 50 ms)", "v . (tau - g)",
            where + "test_power_balance_along_a_forward_simulated_motion", 1e-6, err["power"], "over max |power|"),
    ]


# ---------------------------------------------------------------------------------------- 4
def report_models(ctx: Context) -> list[Row]:
    from psm_model.poe import dynamics, report_models as rm
    from psm_model.poe.lie import inverse_transform, transform_inertia

    rng = ctx.rng("report")
    n = max(2, ctx.samples // 10)
    ours = ctx.poe("simplified")
    rotate_pi = np.diag([-1.0, -1.0, 1.0, 1.0])
    simplified, ambf, printed = rm.simplified_model(), rm.ambf_model(), rm.ambf_model(wrist_yaw_typo=True)
    screws = max(worst(ctx.poe(v).space_jacobian(np.zeros(7), "jaw_link").T, simplified.screws)
                 for v in ("simplified", "full"))
    q = ours.random_configuration(rng, n)
    fk_simplified = worst(simplified.forward_kinematics(q), ours.forward_kinematics(q, "jaw_link") @ rotate_pi)
    shut = q.copy()
    shut[:, 6] = 0.0
    fk_ambf = worst(ambf.forward_kinematics(shut), ours.forward_kinematics(shut))
    fk_printed = worst(printed.forward_kinematics(shut), ours.forward_kinematics(shut))
    inertias = max(worst(transform_inertia(inverse_transform(ours.home_pose(link)) @ ambf.link_frames[i],
                                           ambf.inertias[i]), ours.tree.inertias[i])
                   for i, link in enumerate(ours.tree.names))
    tree = rm.ambf_model(jaw_axis="wrist_yaw").tree()
    v, a = rng.normal(size=q.shape), rng.normal(size=q.shape)
    tau = dynamics.inverse_dynamics(tree, q, v, a, ours.gravity)
    rne = worst(tau, ours.rnea(q, v, a)) / max(1.0, float(np.abs(tau).max()))
    mass = worst(dynamics.mass_matrix(tree, q), ours.mass_matrix(q))
    where = "poe/test_report_models.py::"
    return [
        Row("simplified model (3.1.2) S, S7 = S6 included", "space screws of both URDF variants at q = 0",
            where + "test_simplified_screws_equal_ours_including_s7_equal_to_s6", 1e-12, screws),
        Row("simplified model FK", "our jaw frame turned by pi about z",
            where + "test_simplified_home_is_the_jaw_frame_turned_by_pi_not_the_tip", 1e-12, fk_simplified),
        Row("AMBF model FK, S6 corrected to 0.0065, jaw shut", "our tip FK",
            where + "test_ambf_printed_wrist_yaw_screw_misses_the_wrist_yaw_axis", 1e-12, fk_ambf),
        Row("AMBF model FK with the printed S6 (0.065)", "our tip FK (must differ)",
            where + "test_ambf_printed_wrist_yaw_screw_misses_the_wrist_yaw_axis", 1e-3, fk_printed, kind="min"),
        Row("AMBF G1..G7 / 100, moved to our link frames", "URDF spatial inertias",
            where + "test_ambf_inertias_at_the_link_frames_equal_the_urdf_inertials", 1e-15, inertias),
        Row("AMBF RNE (corrected, jaw about the wrist-yaw axis)", "our simplified RNE",
            where + "test_ambf_dynamics_with_the_wrist_yaw_jaw_equal_ours", 1e-12, rne, "over max(1, max |tau|)"),
        Row("AMBF mass matrix (same corrections)", "our simplified M",
            where + "test_ambf_dynamics_with_the_wrist_yaw_jaw_equal_ours", 1e-13, mass),
    ]


# ---------------------------------------------------------------------------------------- 5
def inverse_kinematics(ctx: Context) -> list[Row]:
    from dh_reference import dh_tip

    from psm_model import ik, trajectory

    rng = ctx.rng("ik")
    n = 10 * ctx.samples
    err = dict.fromkeys(["numpy_fk", "cf_p", "cf_r", "cf_q", "cf_fail", "cf_out", "it_p", "it_r", "it_q",
                         "it_fail", "it_out", "paths", "rates"], 0.0)
    for model, tool in VARIANTS:
        psm = ctx.psm(model, tool)
        geometry = ik.geometry_of(psm)
        q = psm.random_configuration(rng, n)
        fk = geometry.forward_kinematics(q[:, :6])
        err["numpy_fk"] = max(err["numpy_fk"], worst(fk, psm.forward_kinematics(q)),
                              worst(fk[: max(10, n // 10)], [dh_tip(qk, tool) for qk in q[: max(10, n // 10)]]))
        targets = psm.forward_kinematics(q)
        result = ik.solve_path(psm, targets, method="closed-form")
        err["cf_fail"] += int(np.count_nonzero(~(result.status == ik.IKStatus.OK)))
        position, orientation = ik.pose_residuals(psm.forward_kinematics(result.configurations()), targets)
        err["cf_p"], err["cf_r"] = max(err["cf_p"], float(position.max())), max(err["cf_r"], float(orientation.max()))
        err["cf_out"] += int(np.count_nonzero(~((result.q >= psm.lower_limits[:6])
                                                & (result.q <= psm.upper_limits[:6])).all(axis=1)))
        unique = q[:, 2] > 0.03
        difference = result.q - q[:, :6]
        difference[:, 3] = np.mod(difference[:, 3] + np.pi, 2 * np.pi) - np.pi
        err["cf_q"] = max(err["cf_q"], float(np.abs(difference[unique]).max()))
        if tool != "400006":
            continue
        q_it = psm.random_configuration(rng, n)
        q_it[:, 2] = rng.uniform(0.02, psm.upper_limits[2], n)
        targets = psm.forward_kinematics(q_it)
        result = ik.solve_path(psm, targets, method="iterative", options=ik.IterativeOptions(warm_start=False))
        err["it_fail"] += int(np.count_nonzero(~(result.status == ik.IKStatus.OK)))
        position, orientation = ik.pose_residuals(geometry.forward_kinematics(result.q), targets)
        err["it_p"], err["it_r"] = max(err["it_p"], float(position.max())), max(err["it_r"], float(orientation.max()))
        err["it_out"] += int(np.count_nonzero(~((result.q >= psm.lower_limits[:6])
                                                & (result.q <= psm.upper_limits[:6])).all(axis=1)))
        closed = ik.solve_path(psm, targets, method="closed-form")
        unique = closed.q[:, 2] > 0.03
        difference = result.q - closed.q
        difference[:, 3] = np.mod(difference[:, 3] + np.pi, 2 * np.pi) - np.pi
        err["it_q"] = max(err["it_q"], float(np.abs(difference[unique]).max()))
    full = ctx.psm("full")
    for name in sorted(trajectory.PATHS):
        path = trajectory.PATHS[name]()
        closed = ik.solve_path(full, path, method="closed-form")
        iterative = ik.solve_path(full, path, method="iterative")
        err["paths"] = max(err["paths"], worst(iterative.q, closed.q) if closed.ok and iterative.ok else np.inf)
        joints = ik.joint_path(full, trajectory.PATHS[name](samples=1001), jaw=0.0)
        path = trajectory.PATHS[name](samples=1001)
        for k in range(0, 1001, 50):
            twist = np.hstack([path.velocity[k], path.angular_velocity[k]])
            err["rates"] = max(err["rates"], worst(full.frame_jacobian(joints.q[k]) @ joints.velocity[k], twist))
    unreachable = ik.solve_path(full, trajectory.crown(preset="report"))
    failed = set(np.flatnonzero(unreachable.status != ik.IKStatus.OK).tolist())
    pitch = unreachable.q[sorted(failed), 1]
    clamped = int(np.count_nonzero(np.abs(pitch) <= full.upper_limits[1]))
    mismatch = len(failed ^ set(range(64, 79))) + clamped
    pinocchio_fk = "Pinocchio FK"
    numpy_fk = "numpy FK of PsmGeometry (no Pinocchio)"
    cf, it = "ik/test_closed_form.py::", "ik/test_iterative.py::"
    return [
        Row("numpy FK used by the IK (PsmGeometry), 4 variants", "Pinocchio FK and the DH table",
            cf + "test_geometry_measured_from_the_model_matches_the_dh_table", 1e-12, err["numpy_fk"]),
        Row("closed form: tip position of FK(IK(x)), 10 N random poses x 4 variants", pinocchio_fk,
            cf + "test_fk_of_ik_is_the_target_over_random_reachable_poses", 1e-12, err["cf_p"], "m"),
        Row("closed form: tip orientation of FK(IK(x))", pinocchio_fk,
            cf + "test_fk_of_ik_is_the_target_over_random_reachable_poses", 1e-10, err["cf_r"], "rad"),
        Row("closed form: joints where the solution is unique (insertion > 3 cm)", "the sampled joints",
            cf + "test_fk_of_ik_is_the_target_over_random_reachable_poses", 1e-9, err["cf_q"]),
        Row("closed form: samples failed or outside the limits", "0",
            cf + "test_fk_of_ik_is_the_target_over_random_reachable_poses", 0.0, err["cf_fail"] + err["cf_out"],
            "count"),
        Row("iterative (cold start): tip position, 10 N random poses x full, simplified", numpy_fk,
            it + "test_cold_start_pose_ik_converges_over_random_reachable_poses", 1e-8, err["it_p"], "m"),
        Row("iterative (cold start): tip orientation", numpy_fk,
            it + "test_cold_start_pose_ik_converges_over_random_reachable_poses", 1e-8, err["it_r"], "rad"),
        Row("iterative: joints where unique", "closed form",
            it + "test_cold_start_pose_ik_converges_over_random_reachable_poses", 1e-8, err["it_q"]),
        Row("iterative: samples failed or outside the limits", "0",
            it + "test_cold_start_pose_ik_converges_over_random_reachable_poses", 0.0,
            err["it_fail"] + err["it_out"], "count"),
        Row("iterative joints along crown, circle, line (warm started)", "closed form",
            it + "test_closed_form_and_iterative_agree_along_the_default_paths", 1e-8, err["paths"]),
        Row("joint rates of joint_path: J qd", "the path's tip twist (v, w)",
            "ik/test_rates.py::test_joint_rates_map_to_the_tip_twist_and_match_finite_differences", 1e-12,
            err["rates"]),
        Row("report crown preset: rows reported unreachable other than 64-78, or returned with pitch clamped",
            "samples 64-78 (15 of 200) need pitch beyond 0.925",
            "test_trajectory.py::test_report_crown_preset_is_partly_outside_the_pitch_limit", 0.0,
            float(mismatch), "count"),
    ]


# ---------------------------------------------------------------------------------------- 6
AMPLITUDE = np.array([0.5, 0.4, 0.05, 1.0, 0.8, 0.8, 0.5])
OMEGA = np.array([1.3, 2.1, 0.7, 3.0, 2.5, 1.9, 1.1])
PHASE = np.array([0.3, -0.2, 1.0, 0.0, 0.7, -1.1, 0.4])
CENTRE = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0, 0.5])


def _sinusoid(t, phase=PHASE):
    angle = OMEGA * np.asarray(t)[:, None] + phase
    return (CENTRE + AMPLITUDE * np.sin(angle), AMPLITUDE * OMEGA * np.cos(angle),
            -AMPLITUDE * OMEGA ** 2 * np.sin(angle))


def inverse_dynamics(ctx: Context) -> list[Row]:
    import psm_model
    from reduced_reference import ReducedReference

    from psm_model import ik, trajectory
    from psm_model.derivatives import JointReference, spline_rates
    from psm_model.inverse_dynamics import effort_profile, gravity_efforts, inverse_dynamics as run_id, make_backend
    from psm_model.simulate import integrate, simulate_tracking

    rng = ctx.rng("id")
    n = ctx.samples
    err = dict.fromkeys(["pin", "gravity", "poe", "poe_g"], 0.0)
    zero = np.zeros(7)
    for model in ("full", "simplified"):
        psm = ctx.psm(model)
        ref = ReducedReference(psm.urdf_path, psm.joint_names)
        q = psm.random_configuration(rng, n)
        v, a = rng.uniform(-1.0, 1.0, (n, 7)), rng.uniform(-5.0, 5.0, (n, 7))
        pinocchio, poe = make_backend("pinocchio", psm), make_backend("poe", psm)
        tau = run_id(pinocchio, q, v, a)
        err["pin"] = max(err["pin"], worst_relative_one(tau, [ref.rnea(*s) for s in zip(q, v, a)]))
        gravity = gravity_efforts(pinocchio, q)
        err["gravity"] = max(err["gravity"], worst_relative_one(gravity, [ref.rnea(x, zero, zero) for x in q]),
                             worst_relative_one(gravity, psm.rnea(q, np.zeros_like(q), np.zeros_like(q))))
        scale = float(np.abs(tau).max())
        err["poe"] = max(err["poe"], worst(run_id(poe, q, v, a), tau) / scale)
        err["poe_g"] = max(err["poe_g"], worst(gravity_efforts(poe, q), gravity) / scale)
    spline = {}
    for dt in (0.01, 0.005):
        t = np.arange(0.0, 2.0 + dt / 2, dt)
        q, v, a = _sinusoid(t)
        v_s, a_s = spline_rates(t, q)
        spline[dt] = (worst(v_s, v), worst(a_s, a), worst(a_s[5:-5], a[5:-5]))
    # forward(inverse(tau)) without gravity, analytic rates (test_simulate.py's sinusoid)
    t = np.arange(0.0, 2.0 + 0.005, 0.01)
    phase = np.full(7, 0.3)
    reference = JointReference(t, *_sinusoid(t, phase))
    no_gravity = psm_model.load_model("full", gravity=(0.0, 0.0, 0.0))
    runs = simulate_tracking(no_gravity, reference, make_backend("pinocchio", no_gravity))
    ff, ct = runs["feedforward"], runs["computed_torque"]
    fwd = (worst(ff.q, ff.q_reference), float(ff.tip_position_error.max()), worst(ct.q, ct.q_reference))
    # zero effort: kinetic + potential energy (both on the mimic-free tree) is conserved
    import pinocchio as pin

    full = ctx.psm("full")
    ref = ReducedReference(full.urdf_path, full.joint_names)
    times = np.linspace(0.0, 0.3, 601)
    q0 = full.random_configuration(rng)
    q0[2] = 0.12
    q_sim, v_sim, diverged = integrate(full, times, np.zeros((2 * len(times) - 1, 7)), q0, rng.uniform(-0.5, 0.5, 7))
    mass = sum(inertia.mass for inertia in ref.model.inertias)

    def energy(qk, vk):
        com = pin.centerOfMass(ref.model, ref.data, ref.q_full(qk))
        return ref.kinetic_energy(qk, vk) - mass * full.gravity @ com

    energies = np.array([energy(qk, vk) for qk, vk in zip(q_sim, v_sim)])
    drift = worst(energies, energies[0]) if diverged is None else np.inf
    # computed torque under gravity with spline rates
    q = _sinusoid(t, phase)[0]
    reference = JointReference(t, q, *spline_rates(t, q))
    ct = simulate_tracking(full, reference, make_backend("pinocchio", full),
                           controllers=("computed_torque",))["computed_torque"]
    under_gravity = (float(ct.tip_position_error.max()), float(np.abs(ct.joint_error).max()))
    # psm-ik's default paths through psm-id's code path: closed-form IK, spline rates, RK4 at 1 ms
    backend = make_backend("pinocchio", full)
    tip = orientation = 0.0
    for name in sorted(trajectory.PATHS):
        path = trajectory.PATHS[name]()
        solution = ik.solve_path(full, path)
        solution.raise_for_status()
        profile = effort_profile(backend, path.t, solution.configurations())
        reference = JointReference(path.t, solution.configurations(), profile.velocity, profile.acceleration)
        ct = simulate_tracking(full, reference, backend, controllers=("computed_torque",))["computed_torque"]
        tip = max(tip, float(ct.tip_position_error.max()) if ct.diverged_at is None else np.inf)
        orientation = max(orientation, float(ct.tip_orientation_error.max()))
    dyn, sim, cli = "dynamics/test_inverse_dynamics.py::", "dynamics/test_simulate.py::", "cli/test_psm_id.py::"
    deriv = "dynamics/test_derivatives.py::test_sinusoid_rates_within_stated_error"
    rel = "over 1 + |ref|"
    return [
        Row("efforts, pinocchio backend (rneaInParallel), full and simplified", "G^T rnea_full(G q + b, G v, G a)",
            dyn + "test_pinocchio_backend_equals_reduced_full_tree; " + cli
            + "test_efforts_equal_reduced_full_tree_with_rate_columns", 1e-10, err["pin"], rel),
        Row("gravity-only efforts", "reduced rnea(q, 0, 0) and PsmModel.rnea(q, 0, 0)",
            dyn + "test_gravity_efforts_are_rnea_at_rest; " + cli + "test_gravity_only_and_gravity_vector", 1e-10,
            err["gravity"], rel),
        Row("efforts, poe backend (hand-written RNE)", "pinocchio backend",
            dyn + "test_poe_backend_agrees_with_pinocchio; " + cli + "test_poe_backend_agrees", 1e-8, err["poe"],
            "over max |tau|"),
        Row("gravity efforts, poe backend", "pinocchio backend", dyn + "test_poe_backend_agrees_with_pinocchio",
            1e-8, err["poe_g"], "over max |tau|"),
        Row("spline velocity, 10 ms samples", "analytic sinusoid (up to 3 rad/s)", deriv, 1e-8, spline[0.01][0],
            "rad/s"),
        Row("spline acceleration, 10 ms samples", "analytic sinusoid", deriv, 5e-6, spline[0.01][1], "rad/s^2"),
        Row("spline acceleration, 10 ms, interior", "analytic sinusoid", deriv, 1e-7, spline[0.01][2], "rad/s^2"),
        Row("spline velocity, 5 ms samples", "analytic sinusoid", deriv, 3e-10, spline[0.005][0], "rad/s"),
        Row("spline acceleration, 5 ms samples", "analytic sinusoid", deriv, 3e-7, spline[0.005][1], "rad/s^2"),
        Row("total energy with zero effort, RK4 0.5 ms steps over 0.3 s (arm falling)",
            "its initial value (mimic-free tree)",
            sim + "test_energy_is_conserved_without_effort", 1e-7, drift, "J"),
        Row("forward(inverse(tau)), open loop, no gravity, 2 s: joints", "the trajectory",
            sim + "test_forward_of_inverse_returns_the_trajectory", 5e-7, fwd[0], "rad, m"),
        Row("forward(inverse(tau)), open loop, no gravity: tip", "the trajectory through FK",
            sim + "test_forward_of_inverse_returns_the_trajectory", 5e-9, fwd[1], "m"),
        Row("computed torque, no gravity: joints", "the trajectory",
            sim + "test_forward_of_inverse_returns_the_trajectory", 3e-9, fwd[2], "rad, m"),
        Row("computed torque under gravity, 2 s sinusoid, spline rates: tip", "the trajectory through FK",
            sim + "test_computed_torque_tracks_under_gravity", 1e-9, under_gravity[0], "m"),
        Row("computed torque under gravity: joints", "the trajectory",
            sim + "test_computed_torque_tracks_under_gravity", 1e-8, under_gravity[1], "rad, m"),
        Row("computed torque along psm-ik crown, circle, line: tip position", "the IK targets' joints through FK",
            cli + "test_tip_tracks_psm_ik_paths_under_computed_torque", 1e-6, tip, "m"),
        Row("computed torque along crown, circle, line: tip orientation", "the same",
            cli + "test_tip_tracks_psm_ik_paths_under_computed_torque", 1e-6, orientation, "rad"),
    ]


SECTIONS = (
    ("URDF kinematics", urdf_kinematics),
    ("Pinocchio with mimic joints", mimic_model),
    ("Hand-written PoE / RNE against Pinocchio", poe_vs_pinocchio),
    ("Hand-written PoE / RNE: identities without Pinocchio", poe_identities),
    ("The report's own models", report_models),
    ("Inverse kinematics", inverse_kinematics),
    ("Inverse dynamics and simulation", inverse_dynamics),
)


def markdown_table(rows: list[Row]) -> str:
    lines = ["| quantity | checked against | where (tests/...) | tolerance | worst measured |", "|---|---|---|---|---|"]
    lines += ["| " + " | ".join(row.cells()) + " |" for row in rows]
    return "\n".join(lines)


def get_argument_parser() -> argparse.ArgumentParser:
    from psm_model.cli._common import ArgumentParser

    parser = ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=200, metavar="N",
                        help="random states per dynamics comparison (IK: 10 N poses per variant; default 200)")
    parser.add_argument("--seed", type=int, default=0, help="seed of the random states (default 0)")
    return parser


def main(argv=None) -> int:
    from psm_model.cli._common import report_errors

    return report_errors(PROGRAM)(_run)(argv)


def _run(argv) -> int:
    parser = get_argument_parser()
    args = parser.parse_args(argv)
    if args.samples < 1:
        parser.error(f"--samples must be >= 1, got {args.samples}")
    if not (TESTS / "reduced_reference.py").is_file():
        print(f"{PROGRAM}: error: the test references are missing: {TESTS} (run from a clone of the repository)",
              file=sys.stderr)
        return 2
    logging.basicConfig(level=logging.WARNING, format="%(name)s: %(levelname)s: %(message)s")
    sys.path.insert(0, str(TESTS))
    ctx = Context(args.samples, args.seed)
    failures = []
    start = time.perf_counter()
    out = [f"Command: `python scripts/validation_report.py --samples {args.samples} --seed {args.seed}`, "
           f"{datetime.now(timezone.utc):%Y-%m-%d %H:%M} UTC, {platform.machine()} {platform.system()}, "
           f"Python {platform.python_version()}, pin {_version('pin')}, numpy {np.__version__}."]
    for title, section in SECTIONS:
        rows = section(ctx)
        failures += [f"{title}: {row.quantity}" for row in rows if not row.ok]
        out += ["", f"### {title}", "", markdown_table(rows)]
    out += ["", f"{'Every figure is within its bound' if not failures else 'OUT OF BOUND: ' + '; '.join(failures)}"
                f" ({time.perf_counter() - start:.0f} s)."]
    print("\n".join(out))
    return 0 if not failures else 1


def _version(distribution: str) -> str:
    from importlib import metadata

    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return "?"


if __name__ == "__main__":
    sys.exit(main())
