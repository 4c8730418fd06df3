#!/usr/bin/env python
"""Regenerate the RBE501 report's results from this project's model, in one command.

Usage: ``python scripts/reproduce_report.py [--out DIR] [--check]`` (default ``docs/figures/report``).

What it computes (docs/report.md sets each result beside the report's claim):

- **Figs. 6-8, the crown.** The default crown of :func:`psm_model.trajectory.crown` solved by
  the report's iterative IK (section 4.1, gradient steps above an error of 0.1, damped
  least squares below) on the ``simplified`` model; the same joints drive the ``full``
  (parallelogram) model, as the report did, and both tip paths are checked through
  Pinocchio's forward kinematics; the closed-form IK solves the same targets independently.
  The error over iterations (Fig. 8) for every sample, warm-started along the path and
  cold-started from the home configuration.
- **The report's crown preset** (a = 0.1, b = 0.05, c = 0.1 m): which samples the joint
  limits make unreachable, the pitch each one needs, and the report's literal equation
  (x = y = a sin(theta)), which traces an arc in the vertical plane x = y.
- **Fig. 10, efforts.** Inverse dynamics (RNEA, full model, rbe501 parameters) along the
  circle and the line, with the gravity part, the simplified model, and the hand-written
  ``poe`` backend as a cross-check.
- **Figs. 9 and 14, tracking under simulation.** The efforts integrated by the forward
  dynamics (RK4, 1 ms) under feedforward alone and under computed torque, for the crown, the
  circle and the line: tip paths and tip errors over time.
- **Sections 3.1-3.2, tables.** The S and M tables (``psm_model.validation.screw_tables``), the
  report's printed ones and their differences, the report's M01..M67 product with its
  printed and corrected M67, and the link inertias against the report's G (/100).

Outputs in DIR: ``fig06_08_crown_ik.png``, ``crown_report_preset.png``,
``fig10_efforts_circle_line.png``, ``fig09_14_simulated_tracking.png``, ``tables.md`` and
``summary.json`` (the key numbers). Everything is computed and rendered first and written
only at the end, each file to a temporary name and renamed, so a failed run writes nothing.
Progress goes to stderr on a terminal only; the summary lines go to stdout. ``--check`` writes
nothing: it computes the summary and the tables (not the figures) and compares them with
``summary.json`` and ``tables.md`` in DIR (numbers to 1e-9 + 1e-6 relative, the rest exactly).
Exit codes: 0; 1 when ``--check`` finds DIR out of date (one line naming the first
difference); 2 with one line on stderr for a bad option, a bad ``--out`` or a library error.
"""

from __future__ import annotations

import argparse
import io
import json
import re
import sys
import time
from pathlib import Path

import numpy as np

SCRIPT_DIR = Path(__file__).resolve().parent
REPO_ROOT = SCRIPT_DIR.parent
DEFAULT_OUT = REPO_ROOT / "docs" / "figures" / "report"
PROGRAM = "reproduce_report.py"
#: Resolution of the PNGs (kept modest: the figures are committed).
DPI = 80
#: Output file names.
OUTPUTS = ("fig06_08_crown_ik.png", "crown_report_preset.png", "fig10_efforts_circle_line.png",
           "fig09_14_simulated_tracking.png", "tables.md", "summary.json")
#: The computed-torque tip error bound the project asserts [m].
TIP_ERROR_BOUND = 1e-6
#: Samples drawn with the arm sketch in Fig. 7.
SKETCH_FRACTIONS = (0.0, 0.35, 0.7)

# The report's printed matrices (sections 3.1.2, 3.1.3), as printed, for the comparison.
REPORT_S_SIMPLIFIED = np.array([
    [0, -1, 0, 0, -1, 0, 0],
    [-1, 0, 0, 0, 0, -1, -1],
    [0, 0, 0, -1, 0, 0, 0],
    [0, 0, 0, 0, 0, 0.0065, 0.0065],
    [0, 0, 0, 0, -0.0156, 0, 0],
    [0, 0, -1, 0, 0, 0, 0]], dtype=float)
REPORT_S_AMBF = np.array([
    [0, -1, 0, 0, -1, 0, 0],
    [-1, 0, 0, 0, 0, -1, 0],
    [0, 0, 0, -1, 0, 0, -1],
    [0, 0, 0, 0, 0, 0.065, 0],
    [0, 0, 0, 0, -0.0156, 0, 0],
    [0, 0, -1, 0, 0, 0, 0]], dtype=float)
REPORT_M_SIMPLIFIED = np.array([[1, 0, 0, 0], [0, 0, -1, 0], [0, 1, 0, 0.0065], [0, 0, 0, 1]], dtype=float)
REPORT_M_AMBF = np.array([[0, 1, 0, 0], [1, 0, 0, 0], [0, 0, -1, -0.0037], [0, 0, 0, 1]], dtype=float)
#: The report's lengths (section 3.1.3) [m].
L_RCC, L_TOOL, L_PITCH2YAW, L_YAW2CTRLPNT = 0.4318, 0.4162, 0.0091, 0.0102
#: The report's masses [kg] and the diagonals of G1..G7 (rotational part, x10-scaled model).
REPORT_MASSES = (5.0, 5.0, 2.0, 1.0, 1.0, 1.0, 2.0)
REPORT_G_DIAGONALS = ((0.2458, 0.2458, 0.0150), (13.7647, 0.7060, 13.870), (0.09508, 0.2877, 0.2418),
                      (1.1920, 1.1920, 0.0009), (0.0008, 0.0028, 0.0028), (0.0002, 0.0002, 0.0002),
                      (0.0009, 0.0005, 0.0008))
ROW_NAMES = ("w_x", "w_y", "w_z", "v_x", "v_y", "v_z")


def _pose(rotation, position) -> np.ndarray:
    out = np.eye(4)
    out[:3, :3] = rotation
    out[:3, 3] = position
    return out


def _floats(array) -> list:
    """A numpy array as nested lists of Python floats (zeros cleaned of their sign)."""
    return (np.asarray(array, dtype=float) + 0.0).tolist()


# ------------------------------------------------------------------------------ the crown (Figs. 6-8)
def crown_ik(full, simplified) -> dict:
    """The default crown through the report's iterative IK, the full model and the closed form."""
    from psm_model import ik, trajectory

    path = trajectory.crown()
    options = ik.IterativeOptions(far_step="gradient")           # the report's far phase
    iterative = ik.solve_path(simplified, path, method="iterative", options=options).raise_for_status()
    cold = ik.solve_iterative(simplified, path.position, path.rotation,
                              options=ik.IterativeOptions(far_step="gradient", warm_start=False))
    closed = ik.solve_path(full, path, method="closed-form").raise_for_status()
    configurations = iterative.configurations()
    targets = path.transforms
    tip_simplified = simplified.forward_kinematics(configurations)
    tip_full = full.forward_kinematics(configurations)
    tip_closed = full.forward_kinematics(closed.configurations())
    residual = {name: ik.pose_residuals(achieved, targets) for name, achieved in
                (("simplified", tip_simplified), ("full", tip_full), ("closed_form_full", tip_closed))}
    roll_turns = np.round((iterative.q[:, 3] - closed.q[:, 3]) / (2 * np.pi))
    joint_difference = np.abs(iterative.q - closed.q - np.outer(roll_turns, [0, 0, 0, 2 * np.pi, 0, 0])).max()
    return {"path": path, "iterative": iterative, "cold": cold, "closed": closed,
            "tip_simplified": tip_simplified, "tip_full": tip_full, "residual": residual,
            "joint_difference": float(joint_difference),
            "full_vs_simplified_tip_m": float(np.linalg.norm(tip_full[:, :3, 3] - tip_simplified[:, :3, 3],
                                                             axis=1).max())}


def report_crown(full, simplified) -> dict:
    """The report's crown preset: reachability, the pitch it needs, and the literal equation."""
    from psm_model import ik, trajectory

    path = trajectory.crown(preset="report")
    closed = ik.solve_path(full, path, method="closed-form")
    iterative = ik.solve_path(simplified, path, method="iterative", options=ik.IterativeOptions(far_step="gradient"))
    cold = ik.solve_iterative(simplified, path.position, path.rotation,
                              options=ik.IterativeOptions(far_step="gradient", warm_start=False, restarts=0))
    theta = np.arctan2(path.position[:, 1], path.position[:, 0])
    ok = np.setdiff1d(np.arange(len(path)), closed.failed_rows)
    position, orientation = ik.pose_residuals(full.forward_kinematics(closed.configurations()[ok]),
                                              path.transforms[ok])

    # The equation as printed: x = y = a sin(theta), same timing and sizes.
    sizes = trajectory.CROWN_PRESETS["report"]
    _, s, _, _ = trajectory.time_scaling(len(path), float(path.t[-1]), "quintic")
    th = -np.pi + 2 * np.pi * s
    literal = np.column_stack([sizes["radius"] * np.sin(th), sizes["radius"] * np.sin(th),
                               sizes["amplitude"] * np.sin(3 * th) - sizes["depth"]])
    literal_poses = np.broadcast_to(_pose(trajectory.HOME_ORIENTATION, np.zeros(3)), (len(th), 4, 4)).copy()
    literal_poses[:, :3, 3] = literal
    literal_ik = ik.solve_path(full, literal_poses, method="closed-form")
    # On the arc: z is the cubic b (3u - 4u^3) - c of u = x / a (sin 3th = 3 sin th - 4 sin^3 th).
    u = literal[:, 0] / sizes["radius"]
    cubic_gap = np.abs(literal[:, 2] - (sizes["amplitude"] * (3 * u - 4 * u ** 3) - sizes["depth"])).max()
    return {"path": path, "closed": closed, "iterative": iterative, "cold": cold, "theta": theta,
            "reachable_residual": (float(position.max()), float(orientation.max())),
            "literal": literal, "literal_ik": literal_ik, "literal_cubic_gap": float(cubic_gap),
            "literal_plane_gap": float(np.abs(literal[:, 0] - literal[:, 1]).max())}


# ------------------------------------------------------------------------------ efforts and simulation
def dynamics(full, simplified) -> dict:
    """Efforts along crown, circle and line (closed-form joints), and their forward simulation.

    Returns ``{"paths": {name: ...}, "weightless_line": SimulationResult, "gravity_home": ...}``:
    per path the efforts (full model), their gravity part, the simplified model's and the
    ``poe`` backend's efforts on the same joints, and both controllers' simulations; the line
    simulated open loop once more without gravity (no unstable mode); the gravity efforts of
    both models at the home configuration.
    """
    import psm_model
    from psm_model import ik, trajectory
    from psm_model.derivatives import JointReference
    from psm_model.inverse_dynamics import effort_profile, gravity_efforts
    from psm_model.simulation import simulate_tracking

    poe = psm_model.PoeModel.from_urdf(full.urdf_path, gravity=full.gravity)
    paths = {}
    for name in ("crown", "circle", "line"):
        path = trajectory.PATHS[name]()
        joints = ik.solve_path(full, path).raise_for_status().configurations()
        profile = effort_profile(full, path.t, joints)
        reference = JointReference(path.t, joints, profile.velocity, profile.acceleration)
        paths[name] = {
            "path": path, "profile": profile,
            "gravity": gravity_efforts(full, joints),
            "simplified": effort_profile(simplified, path.t, joints).effort,
            "poe": effort_profile(poe, path.t, joints).effort,
            "simulation": simulate_tracking(full, reference),
        }
    weightless = psm_model.load_model("full", params="rbe501", gravity=(0.0, 0.0, 0.0))
    line = paths["line"]
    profile = effort_profile(weightless, line["path"].t, line["profile"].q)
    reference = JointReference(line["path"].t, profile.q, profile.velocity, profile.acceleration)
    open_loop = simulate_tracking(weightless, reference, controllers=("feedforward",))
    home = np.array([*ik.HOME_CONFIGURATION, 0.0])  # the iterative IK's first seed, jaw closed
    return {"paths": paths, "weightless_line": open_loop["feedforward"],
            "gravity_home": {"q": home, "full": gravity_efforts(full, home[None])[0],
                             "simplified": gravity_efforts(simplified, home[None])[0],
                             "full_pitch_by_body": pitch_gravity_by_body(full, home)}}


def pitch_gravity_by_body(psm, q) -> dict:
    """Each body's share of the gravity effort on ``pitch`` at q (7,): body -> (mass [kg], effort [N m]).

    On the mimic-free tree with every other body's inertia zeroed, mapped to the actuated
    joints by the mimic map (tau = G^T tau_full).
    """
    import pinocchio as pin

    tree = psm.full_model
    matrix = psm.mimic_map.matrix
    q_full = matrix @ q + psm.mimic_map.offset
    bodies = {}
    for frame in tree.frames:  # the first body frame of each joint is its link (later ones are fixed children)
        if frame.type == pin.FrameType.BODY:
            bodies.setdefault(frame.parentJoint, frame.name)
    pitch = psm.joint_names.index("pitch")
    shares = {}
    for joint in range(1, tree.njoints):
        single = tree.copy()
        for other in range(1, tree.njoints):
            if other != joint:
                single.inertias[other] = pin.Inertia.Zero()
        effort = matrix.T @ pin.computeGeneralizedGravity(single, single.createData(), q_full)
        shares[bodies.get(joint, tree.names[joint])] = (float(tree.inertias[joint].mass), float(effort[pitch]))
    return shares


# ------------------------------------------------------------------------------ tables (sections 3.1-3.2)
def report_link_frames() -> dict:
    """The report's M01..M67 at real scale, multiplied out with the printed and corrected M67."""
    r = {
        "01": [[1, 0, 0], [0, 0, -1], [0, 1, 0]], "12": [[0, 0, -1], [0, 1, 0], [1, 0, 0]],
        "23": [[1, 0, 0], [0, 0, -1], [0, 1, 0]], "34": np.eye(3), "45": [[1, 0, 0], [0, 0, 1], [0, -1, 0]],
        "56": [[0, 0, 1], [0, 1, 0], [-1, 0, 0]], "67": [[0, 1, 0], [0, 0, -1], [-1, 0, 0]],
    }
    p = {"01": [0, 0, 0], "12": [0, 0, 0], "23": [0, L_RCC / 2, 0], "34": [0, 0, (L_TOOL - L_RCC) / 2],
         "45": [0, 0, 0], "56": [0, -(L_TOOL + L_PITCH2YAW) / 2, 0]}

    def product(m67_y):
        frames = [_pose(r[k], p[k]) for k in ("01", "12", "23", "34", "45", "56")]
        frames.append(_pose(r["67"], [0, m67_y, 0]))
        total, origins = np.eye(4), []
        for frame in frames:
            total = total @ frame
            origins.append(total[:3, 3].copy())
        return total, np.array(origins)

    printed, _ = product(-(L_PITCH2YAW / 2) + L_YAW2CTRLPNT)
    corrected, origins = product(-(L_PITCH2YAW / 2 + L_YAW2CTRLPNT))
    return {"printed": printed, "corrected": corrected, "com_origins": origins}


def tables(full, simplified) -> dict:
    """S and M from the model (psm_model.validation.screw_tables), against the report's printed ones."""
    from psm_model.validation import screw_tables as model_tables

    zero = np.zeros(7)
    screws = model_tables.space_screws(full)
    screws_simplified = model_tables.space_screws(simplified)
    tip_z = model_tables.tip_z_screw(full)
    tip_home = full.forward_kinematics(zero, "tool_tip_link")
    wrist_yaw_home = full.forward_kinematics(zero, "wrist_yaw_link")
    ambf_model = np.column_stack([screws[:, :6], tip_z])

    def differences(report, model, columns):
        found = []
        for i, j in zip(*np.nonzero(np.abs(report - model) > 5e-5)):
            found.append({"row": ROW_NAMES[i], "column": columns[j], "report": float(report[i, j]),
                          "model": float(model[i, j])})
        return found

    joints = model_tables.COLUMNS
    frames = report_link_frames()
    flip_z = np.diag([-1.0, -1.0, 1.0])
    inertias = []
    model = simplified.model
    for k, joint in enumerate(joints):
        inertia = model.inertias[model.getJointId(joint)]
        inertias.append({"joint": joint, "report_mass_kg": REPORT_MASSES[k], "model_mass_kg": float(inertia.mass),
                         "report_G_diagonal": list(REPORT_G_DIAGONALS[k]),
                         "report_G_sorted_over_100": sorted(g / 100 for g in REPORT_G_DIAGONALS[k]),
                         "model_principal_moments_kg_m2": _floats(np.linalg.eigvalsh(inertia.inertia)),
                         "com_in_link_frame_m": _floats(inertia.lever)})
    return {
        "markdown_full": model_tables.tables("full"),
        "screws": screws, "screws_simplified": screws_simplified, "tip_z": tip_z,
        "tip_home": tip_home, "wrist_yaw_home": wrist_yaw_home,
        "differences_simplified": differences(REPORT_S_SIMPLIFIED, screws, joints),
        "differences_ambf": differences(REPORT_S_AMBF, ambf_model, (*joints[:6], "tip z")),
        "m_ambf_gap": float(np.abs(REPORT_M_AMBF - tip_home).max()),
        "m_simplified_position_gap": float(np.abs(REPORT_M_SIMPLIFIED[:3, 3] - wrist_yaw_home[:3, 3]).max()),
        "m_simplified_rotation_gap": float(np.abs(REPORT_M_SIMPLIFIED[:3, :3] - wrist_yaw_home[:3, :3]).max()),
        "m_simplified_rotation_gap_after_rz_pi": float(
            np.abs(REPORT_M_SIMPLIFIED[:3, :3] - wrist_yaw_home[:3, :3] @ flip_z).max()),
        "m7_printed_miss_m": float(np.linalg.norm(frames["printed"][:3, 3] - tip_home[:3, 3])),
        "m7_printed_rotation_gap": float(np.abs(frames["printed"][:3, :3] - tip_home[:3, :3]).max()),
        "m7_corrected_miss_m": float(np.linalg.norm(frames["corrected"][:3, 3] - tip_home[:3, 3])),
        "m7_corrected_rotation_gap": float(np.abs(frames["corrected"][:3, :3] - tip_home[:3, :3]).max()),
        "com_origins": frames["com_origins"],
        "inertias": inertias,
    }


# ------------------------------------------------------------------------------ figures
def _figure(width: float, height: float):
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def _png(figure) -> bytes:
    """The figure as a PNG with a 128-colour palette (a third of the RGBA size; the figures are committed)."""
    from PIL import Image

    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI)
    buffer.seek(0)
    image = Image.open(buffer).convert("RGB").quantize(colors=128, method=Image.Quantize.FASTOCTREE)
    out = io.BytesIO()
    image.save(out, format="PNG", optimize=True)
    return out.getvalue()


def _skeleton(psm, q, model_name: str) -> list[tuple[np.ndarray, str]]:
    """Polylines through frame origins at q (7,), in rcm_link, with a line style each.

    The instrument: insertion_link (the tool's base) down the shaft, through the RCM, to the
    wrist and the tip. The full model adds its parallelogram as the tree draws it: back bar
    pivot A -> bottom bar pivot -> carrier pivot -> insertion stage, A -> top bar pivot, and a
    dashed A -> front bar pivot (both pivots are on yaw_link).
    """
    chains = [(["insertion_link", "roll_link", "wrist_yaw_link", "tool_tip_link"], "-")]
    if model_name == "full":
        chains += [(["back_bar_link", "bottom_bar_link", "carrier_link", "insertion_link"], "-"),
                   (["back_bar_link", "top_bar_link"], "-"), (["back_bar_link", "front_bar_link"], "--")]
    return [(np.array([psm.forward_kinematics(q, frame)[:3, 3] for frame in chain]), style)
            for chain, style in chains]


def _equal_3d(axes, points: np.ndarray) -> None:
    low, high = points.min(axis=0), points.max(axis=0)
    centre, half = (low + high) / 2, max((high - low).max() / 2, 1e-3) * 1.05
    axes.set_xlim(centre[0] - half, centre[0] + half)
    axes.set_ylim(centre[1] - half, centre[1] + half)
    axes.set_zlim(centre[2] - half, centre[2] + half)
    axes.set_box_aspect((1, 1, 1))
    axes.set_xlabel("x [m]", fontsize="small")
    axes.set_ylabel("y [m]", fontsize="small")
    axes.set_zlabel("z [m]", fontsize="small")
    axes.tick_params(labelsize="x-small")


def figure_crown(crown: dict, full, simplified) -> bytes:
    """Figs. 6, 7a, 7b and 8 for the default crown."""
    from psm_model.constants import ARM_JOINTS

    path, iterative, cold = crown["path"], crown["iterative"], crown["cold"]
    figure = _figure(13.5, 8.4)
    grid = figure.add_gridspec(2, 3)
    target = path.position
    axes = figure.add_subplot(grid[0, 0], projection="3d")
    axes.plot(*target.T, color="C0", lw=1.5)
    axes.scatter(*target[0], color="C0", s=15)
    axes.scatter([0], [0], [0], color="k", marker="x")
    axes.text(0, 0, 0.004, "RCM", fontsize="small")
    _equal_3d(axes, np.vstack([target, np.zeros((1, 3))]))
    axes.set_title("Fig. 6: target crown (a=0.04, b=0.02, c=0.10 m)", fontsize="medium")
    q = iterative.configurations()
    sketches = [int(f * (len(q) - 1)) for f in SKETCH_FRACTIONS]
    for column, (psm, name, tips, label) in enumerate((
            (simplified, "simplified", crown["tip_simplified"], "Fig. 7a: simplified model (iterative IK)"),
            (full, "full", crown["tip_full"], "Fig. 7b: full model, same joints"))):
        axes = figure.add_subplot(grid[0, column + 1], projection="3d")
        every = [target, np.zeros((1, 3))]
        for k in sketches:
            for line, style in _skeleton(psm, q[k], name):
                axes.plot(*line.T, color="0.45", lw=1.0, ls=style, marker="o", ms=2)
                every.append(line)
        axes.scatter([0], [0], [0], color="k", marker="x")
        axes.plot(*target.T, color="C0", lw=3, alpha=0.35, label="target")
        axes.plot(*tips[:, :3, 3].T, color="C1", lw=1, label="tip (Pinocchio FK)")
        _equal_3d(axes, np.vstack(every))
        axes.view_init(elev=18, azim=-60)
        axes.set_title(label, fontsize="medium")
        axes.legend(fontsize="x-small", loc="upper left")

    floor = 1e-18
    axes = figure.add_subplot(grid[1, 0])
    for k, trace in enumerate(cold.history):
        axes.semilogy(np.maximum(trace, floor), color="C2", alpha=0.25, lw=0.8,
                      label="cold start from home, each sample" if k == 0 else None)
    for k, trace in enumerate(iterative.history):
        axes.semilogy(np.maximum(trace, floor), color="C0", alpha=0.25, lw=0.8,
                      label="warm start along the path" if k == 0 else None)
    axes.axhline(0.1, color="C3", ls="--", lw=0.8, label="0.1: gradient above, DLS below")
    axes.axhline(1e-11, color="0.5", ls=":", lw=0.8, label="tolerance 1e-11")
    axes.set_xlabel("iteration")
    axes.set_ylabel("|pose error| (m and rad stacked)")
    axes.set_title("Fig. 8: convergence of the pose error", fontsize="medium")
    axes.legend(fontsize="x-small")
    axes.grid(alpha=0.3)

    axes = figure.add_subplot(grid[1, 1])
    for (name, (position, _orientation)), colour, style in zip(crown["residual"].items(), ("C1", "C4", "C5"),
                                                              ("-", "--", "-")):
        axes.semilogy(path.t, np.maximum(position, floor), color=colour, lw=1, ls=style,
                      label={"simplified": "iterative IK, simplified FK",
                             "full": "same joints, full FK",
                             "closed_form_full": "closed-form IK, full FK"}[name])
    axes.set_xlabel("t [s]")
    axes.set_ylabel("tip position residual [m]")
    axes.set_title("final residual per sample (Fig. 8 over time)", fontsize="medium")
    axes.legend(fontsize="x-small")
    axes.grid(alpha=0.3)

    axes = figure.add_subplot(grid[1, 2])
    closed = crown["closed"]
    for j, name in enumerate(ARM_JOINTS):
        axes.plot(path.t, iterative.q[:, j], lw=1.2, label=name + (" [m]" if j == 2 else ""))
        axes.plot(path.t, closed.q[:, j], lw=0.8, ls="--", color="k")
    axes.set_xlabel("t [s]")
    axes.set_ylabel("joint [rad; m]")
    axes.set_title("joints: iterative (colour), closed form (dashed)", fontsize="medium")
    axes.legend(fontsize="x-small", ncol=2)
    axes.grid(alpha=0.3)
    return _png(figure)


def figure_report_crown(report: dict, full) -> bytes:
    """The report's crown preset: reachable and unreachable samples, the pitch they need, and eq. 5.1."""
    path, closed, theta = report["path"], report["closed"], report["theta"]
    failed = closed.failed_rows
    ok = np.setdiff1d(np.arange(len(path)), failed)
    figure = _figure(13.5, 4.6)
    grid = figure.add_gridspec(1, 3)
    axes = figure.add_subplot(grid[0, 0], projection="3d")
    axes.plot(*path.position.T, color="0.7", lw=1)
    axes.scatter(*path.position[ok].T, color="C2", s=6, label=f"reachable ({len(ok)})")
    axes.scatter(*path.position[failed].T, color="C3", s=10, label=f"outside the pitch limit ({len(failed)})")
    axes.plot(*report["literal"].T, color="C0", lw=1.2, ls="--", label="printed x = y = a sin(theta)")
    axes.scatter([0], [0], [0], color="k", marker="x")
    _equal_3d(axes, np.vstack([path.position, report["literal"], np.zeros((1, 3))]))
    axes.view_init(elev=22, azim=-70)
    axes.set_title("report crown (a=0.1, b=0.05, c=0.1 m)", fontsize="medium")
    axes.legend(fontsize="x-small", loc="upper left")

    axes = figure.add_subplot(grid[0, 1])
    limit = float(full.upper_limits[1])
    degrees = np.degrees(theta)
    axes.plot(degrees, closed.q[:, 1], color="0.6", lw=1)
    axes.scatter(degrees[ok], closed.q[ok, 1], color="C2", s=6)
    axes.scatter(degrees[failed], closed.q[failed, 1], color="C3", s=10)
    axes.axhspan(-limit, limit, color="C2", alpha=0.08)
    for value in (-limit, limit):
        axes.axhline(value, color="C3", ls="--", lw=0.8)
    axes.set_xlabel("crown angle theta [deg]")
    axes.set_ylabel("pitch the closed form needs [rad]")
    axes.set_title(f"pitch limit +-{limit:.4g} rad", fontsize="medium")
    axes.grid(alpha=0.3)

    axes = figure.add_subplot(grid[0, 2])
    floor = 1e-18
    for k, trace in enumerate(report["cold"].history):
        bad = k in set(failed.tolist())
        axes.semilogy(np.maximum(trace, floor), color="C3" if bad else "C2", alpha=0.6 if bad else 0.2, lw=0.8)
    axes.axhline(0.1, color="C3", ls="--", lw=0.8)
    axes.set_xlabel("iteration (cold start from home, report's gradient/DLS)")
    axes.set_ylabel("|pose error|")
    axes.set_title("iterative IK: unreachable samples stall (red)", fontsize="medium")
    axes.grid(alpha=0.3)
    return _png(figure)


JOINT_LABELS = ("yaw [N m]", "pitch [N m]", "insertion [N]", "roll [N m]", "wrist_pitch [N m]",
                "wrist_yaw [N m]", "jaw [N m]")


def figure_efforts(dyn: dict) -> bytes:
    """Fig. 10: efforts along the circle and the line."""
    figure = _figure(11.0, 11.5)
    grid = figure.add_gridspec(7, 2)
    for column, name in enumerate(("circle", "line")):
        entry = dyn["paths"][name]
        t = entry["profile"].t
        first = None
        for j, label in enumerate(JOINT_LABELS):
            axes = figure.add_subplot(grid[j, column], sharex=first)
            first = first or axes
            axes.plot(t, entry["profile"].effort[:, j], color="C0", lw=1.3, label="full model")
            axes.plot(t, entry["simplified"][:, j], color="C1", lw=1, ls="--", label="simplified model")
            axes.plot(t, entry["gravity"][:, j], color="0.4", lw=0.9, ls=":", label="gravity part (full)")
            axes.set_ylabel(label, fontsize="small")
            axes.tick_params(labelsize="x-small")
            axes.grid(alpha=0.3)
            if j == 0:
                axes.set_title(f"Fig. 10{'ab'[column]}: joint efforts, {name}", fontsize="medium")
                axes.legend(fontsize="x-small", ncol=3)
        axes.set_xlabel("t [s]")
    return _png(figure)


def figure_tracking(dyn: dict, full) -> bytes:
    """Figs. 9 and 14: simulated tip paths and tip errors under both controllers."""
    figure = _figure(13.5, 8.0)
    grid = figure.add_gridspec(2, 3)
    floor = 1e-18
    for column, name in enumerate(("crown", "circle", "line")):
        entry = dyn["paths"][name]
        results = entry["simulation"]
        target = entry["path"].position
        axes = figure.add_subplot(grid[0, column], projection="3d")
        axes.plot(*target.T, color="C0", lw=3, alpha=0.35, label="target")
        ct = results["computed_torque"]
        tips_ct = _sim_tips(full, ct)
        axes.plot(*tips_ct.T, color="C1", lw=1, label="computed torque")
        ff = results["feedforward"]
        leave = _leaves(ff, 0.005)
        tips_ff = _sim_tips(full, ff, end=leave)
        axes.plot(*tips_ff.T, color="C3", lw=1, label=f"feedforward (until 5 mm off, t={ff.t[leave]:.2f} s)")
        _equal_3d(axes, target)
        axes.set_title(f"Fig. 9 analogue: {name}", fontsize="medium")
        axes.legend(fontsize="x-small", loc="upper left")

        axes = figure.add_subplot(grid[1, column])
        runs = [(ff, "C3", "feedforward"), (ct, "C1", "computed torque")]
        if name == "line":
            runs.append((dyn["weightless_line"], "C2", "feedforward, gravity off"))
        for result, colour, label in runs:
            times, error = _envelope(result.t, result.tip_position_error)
            axes.semilogy(times, np.maximum(error, floor), color=colour, lw=1, label=label)
        axes.axhline(TIP_ERROR_BOUND, color="0.5", ls="--", lw=0.8, label="1e-6 m")
        axes.set_ylim(1e-16, 1e4)
        axes.set_xlabel("t [s]")
        axes.set_ylabel("tip position error [m]")
        axes.set_title(f"Fig. 14 analogue: {name} tracking error", fontsize="medium")
        axes.legend(fontsize="x-small")
        axes.grid(alpha=0.3)
    return _png(figure)


def _sim_tips(psm, result, end=None) -> np.ndarray:
    """Simulated tip positions in rcm_link (at most about 400 of them), up to step ``end``."""
    q = result.q[: (None if end is None else end + 1)]
    return psm.forward_kinematics(q[:: max(1, len(q) // 400)])[:, :3, 3]


def _leaves(result, distance: float) -> int:
    """The first step index where the tip error exceeds ``distance`` [m] (the last one if never)."""
    beyond = np.flatnonzero(result.tip_position_error > distance)
    return int(beyond[0]) if beyond.size else len(result.t) - 1


def _envelope(t, values, points: int = 1000):
    values = np.abs(values)
    if len(t) <= points:
        return t, values
    edges = np.linspace(0, len(t), points + 1).astype(int)[:-1]
    return t[edges], np.maximum.reduceat(values, edges)


# ------------------------------------------------------------------------------ summary and tables.md
def _first_exceeding(result, distance: float):
    beyond = np.flatnonzero(result.tip_position_error > distance)
    return float(result.t[beyond[0]]) if beyond.size else None


def _runs(rows) -> list[list[int]]:
    """Consecutive runs of indices as [first, last] pairs."""
    runs = []
    for r in rows:
        if runs and r == runs[-1][1] + 1:
            runs[-1][1] = int(r)
        else:
            runs.append([int(r), int(r)])
    return runs


def summary(crown, report, dyn, tab, full) -> dict:
    """The key numbers, JSON-ready."""
    import psm_model
    from psm_model.constants import PSM_JOINTS

    iterative, cold, path = crown["iterative"], crown["cold"], crown["path"]
    out = {
        "generated_by": "scripts/reproduce_report.py",
        "psm_model_version": getattr(psm_model, "__version__", "unknown"),
        "model": {"tool": "400006", "params": "rbe501", "gravity_m_per_s2": _floats(full.gravity),
                  "limits_lower": _floats(full.lower_limits), "limits_upper": _floats(full.upper_limits)},
        "crown_default": {
            "samples": len(path), "duration_s": float(path.t[-1]),
            "radius_m": 0.04, "amplitude_m": 0.02, "depth_m": 0.10,
            "iterative_model": "simplified", "iterative_far_step": "gradient (the report's)",
            "all_reached": bool(iterative.ok),
            "tip_position_residual_max_m": {k: float(v[0].max()) for k, v in crown["residual"].items()},
            "tip_orientation_residual_max_rad": {k: float(v[1].max()) for k, v in crown["residual"].items()},
            "full_vs_simplified_tip_max_m": crown["full_vs_simplified_tip_m"],
            "iterative_vs_closed_form_joint_max": crown["joint_difference"],
            "iterations_warm_start": {"mean": float(iterative.iterations.mean()),
                                      "max": int(iterative.iterations.max())},
            "iterations_cold_start": {"mean": float(cold.iterations.mean()), "max": int(cold.iterations.max()),
                                      "all_converged": bool(cold.ok)},
            "first_sample_error_history": _floats(iterative.history[0]),
        },
    }
    closed = report["closed"]
    failed = closed.failed_rows
    theta = np.degrees(report["theta"][failed])
    out["crown_report_preset"] = {
        "samples": len(closed), "radius_m": 0.1, "amplitude_m": 0.05, "depth_m": 0.1,
        "unreachable_samples": [int(r) for r in failed],
        "unreachable_runs": _runs(failed),
        "unreachable_theta_deg": [float(theta.min()), float(theta.max())] if failed.size else None,
        "unreachable_reasons": sorted({closed.reasons[int(r)].split(" ")[1] for r in failed}),
        "pitch_limit_rad": float(full.upper_limits[1]),
        "largest_pitch_needed_rad": float(np.abs(closed.q[:, 1]).max()),
        "reachable_tip_residual_max_m": report["reachable_residual"][0],
        "reachable_tip_orientation_residual_max_rad": report["reachable_residual"][1],
        "iterative_unreachable_samples": [int(r) for r in report["iterative"].failed_rows],
        "iterative_unreachable_position_error_min_m": float(report["iterative"].position_error[
            report["iterative"].failed_rows].min()) if report["iterative"].failed_rows.size else None,
        "printed_equation": {
            "distance_from_plane_x_eq_y_max_m": report["literal_plane_gap"],
            "distance_from_cubic_arc_max_m": report["literal_cubic_gap"],
            "unreachable_samples": [int(r) for r in report["literal_ik"].failed_rows],
        },
    }
    efforts, simulation = {"units": "N m; N for insertion"}, {}
    joints = list(PSM_JOINTS)
    for name, entry in dyn["paths"].items():
        profile = entry["profile"]
        scale = max(float(np.abs(profile.effort).max()), 1.0)
        efforts[name] = {
            "samples": len(profile.t), "duration_s": float(profile.t[-1]),
            "peak": dict(zip(joints, _floats(profile.peak))), "rms": dict(zip(joints, _floats(profile.rms))),
            "gravity_peak": dict(zip(joints, _floats(np.abs(entry["gravity"]).max(axis=0)))),
            "full_minus_simplified_max": dict(zip(joints, _floats(
                np.abs(profile.effort - entry["simplified"]).max(axis=0)))),
            "poe_vs_pinocchio_max_relative": float(np.abs(entry["poe"] - profile.effort).max() / scale),
        }
        results = entry["simulation"]
        simulation[name] = {
            "integrator": "runge-kutta 4, max step 1 ms",
            "computed_torque": results["computed_torque"].metrics(),
            "feedforward": results["feedforward"].metrics(),
            "feedforward_tip_error_exceeds_1e-6_m_at_s": _first_exceeding(results["feedforward"], 1e-6),
            "feedforward_tip_error_exceeds_1e-3_m_at_s": _first_exceeding(results["feedforward"], 1e-3),
        }
    gravity_home = dyn["gravity_home"]
    efforts["gravity_at_home"] = {"q": _floats(gravity_home["q"]),
                                  "full": dict(zip(joints, _floats(gravity_home["full"]))),
                                  "simplified": dict(zip(joints, _floats(gravity_home["simplified"]))),
                                  "full_pitch_by_body": {body: {"mass_kg": mass, "pitch_effort_N_m": effort}
                                                         for body, (mass, effort) in
                                                         gravity_home["full_pitch_by_body"].items()}}
    open_loop = dyn["weightless_line"]
    simulation["line_feedforward_gravity_off"] = open_loop.metrics()
    out["efforts"] = efforts
    out["simulation"] = simulation
    out["tip_error_bound_m"] = TIP_ERROR_BOUND
    out["tables"] = {
        "space_screws_full": _floats(tab["screws"]),
        "space_screws_simplified_minus_full_max": float(np.abs(tab["screws_simplified"] - tab["screws"]).max()),
        "tip_z_screw": _floats(tab["tip_z"]),
        "tip_home_pose": _floats(tab["tip_home"]),
        "wrist_yaw_home_pose": _floats(tab["wrist_yaw_home"]),
        "report_3_1_2_S_differences": tab["differences_simplified"],
        "report_3_1_3_S_differences": tab["differences_ambf"],
        "report_3_1_3_M_gap": tab["m_ambf_gap"],
        "report_3_1_2_M_position_gap_m": tab["m_simplified_position_gap"],
        "report_3_1_2_M_rotation_gap": tab["m_simplified_rotation_gap"],
        "report_3_1_2_M_rotation_gap_after_rz_pi": tab["m_simplified_rotation_gap_after_rz_pi"],
        "report_M7_printed_M67_tip_miss_m": tab["m7_printed_miss_m"],
        "report_M7_corrected_M67_tip_miss_m": tab["m7_corrected_miss_m"],
        "report_M7_rotation_gap": max(tab["m7_printed_rotation_gap"], tab["m7_corrected_rotation_gap"]),
        "report_com_origins_in_rcm_m": _floats(tab["com_origins"]),
        "inertias": tab["inertias"],
    }
    return out


def tables_markdown(tab, summary_tables: dict) -> str:
    """tables.md: the regenerated tables and their differences from the report."""
    lines = ["# The report's tables, regenerated (scripts/reproduce_report.py)", "", tab["markdown_full"].rstrip(), "",
             "The simplified model gives the same screws (largest difference "
             f"{summary_tables['space_screws_simplified_minus_full_max']:.1e}).", "",
             "## Differences from the report's printed matrices", "",
             "| matrix | entry | report | model |", "|---|---|---|---|"]
    for section, key in (("3.1.2 S", "report_3_1_2_S_differences"), ("3.1.3 S", "report_3_1_3_S_differences")):
        found = summary_tables[key]
        if not found:
            lines.append(f"| {section} | (none) | | |")
        for entry in found:
            lines.append(f"| {section} | {entry['row']}, {entry['column']} | {entry['report']:g} "
                         f"| {entry['model']:g} |")
    t = summary_tables
    lines += [
        f"| 3.1.3 M | largest entry difference | | {t['report_3_1_3_M_gap']:.1e} |",
        f"| 3.1.2 M | origin | (0, 0, 0.0065) | gap {t['report_3_1_2_M_position_gap_m']:.1e} m |",
        f"| 3.1.2 M | rotation | [[1,0,0],[0,0,-1],[0,1,0]] | gap {t['report_3_1_2_M_rotation_gap']:g}; "
        f"after Rz(pi): {t['report_3_1_2_M_rotation_gap_after_rz_pi']:.1e} |",
        f"| 3.2 M7 = M01...M67 | tip miss, M67 as printed | | {t['report_M7_printed_M67_tip_miss_m'] * 1000:.4g} mm |",
        f"| 3.2 M7 = M01...M67 | tip miss, M67 corrected | | {t['report_M7_corrected_M67_tip_miss_m']:.1e} m |",
        "", "## Link inertias (simplified model) against the report's G / 100", "",
        "| joint | mass report / model [kg] | sorted G / 100 [kg m^2] | model principal moments [kg m^2] |",
        "|---|---|---|---|"]
    for entry in summary_tables["inertias"]:
        lines.append(f"| {entry['joint']} | {entry['report_mass_kg']:g} / {entry['model_mass_kg']:g} | "
                     + ", ".join(f"{g:.6g}" for g in entry["report_G_sorted_over_100"]) + " | "
                     + ", ".join(f"{g:.6g}" for g in entry["model_principal_moments_kg_m2"]) + " |")
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------ writing
def _write_atomically(path: Path, payload: bytes) -> None:
    from psm_model.io import write_bytes_atomically

    write_bytes_atomically(path, payload)


def get_argument_parser() -> argparse.ArgumentParser:
    from psm_model.cli import ArgumentParser

    parser = ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT, metavar="DIR",
                        help=f"output folder, created if missing (default: {DEFAULT_OUT.relative_to(REPO_ROOT)})")
    parser.add_argument("--check", action="store_true",
                        help="write nothing: compare the computed summary.json and tables.md with those in DIR")
    return parser


def differences(computed, committed, path: str = "summary") -> list[str]:
    """Where two JSON trees differ: numbers beyond 1e-9 + 1e-6 |committed|, anything else at all."""
    if isinstance(computed, dict) and isinstance(committed, dict):
        if set(computed) != set(committed):
            return [f"{path}: keys {sorted(set(computed) ^ set(committed))} in one only"]
        return [d for key in computed for d in differences(computed[key], committed[key], f"{path}.{key}")]
    if isinstance(computed, list) and isinstance(committed, list):
        if len(computed) != len(committed):
            return [f"{path}: {len(computed)} entries, committed {len(committed)}"]
        return [d for k, (a, b) in enumerate(zip(computed, committed)) for d in differences(a, b, f"{path}[{k}]")]
    numbers = (int, float)
    if isinstance(computed, numbers) and isinstance(committed, numbers) and not isinstance(computed, bool) \
            and not isinstance(committed, bool):
        return [] if abs(computed - committed) <= 1e-9 + 1e-6 * abs(committed) else \
            [f"{path}: computed {computed!r}, committed {committed!r}"]
    return [] if computed == committed else [f"{path}: computed {computed!r}, committed {committed!r}"]


NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")


def text_differences(computed: str, committed: str, name: str) -> list[str]:
    """Where two texts differ: the words exactly, the numbers as in :func:`differences`."""
    found = []
    for k, (a, b) in enumerate(zip(computed.splitlines(), committed.splitlines()), 1):
        if NUMBER.sub("#", a) != NUMBER.sub("#", b):
            found.append(f"{name}, line {k}: computed {a!r}, committed {b!r}")
        else:
            numbers = [float(x) for x in NUMBER.findall(a)], [float(x) for x in NUMBER.findall(b)]
            found += [f"{name}, line {k}: {d}" for d in differences(*numbers, path="numbers")]
    if len(computed.splitlines()) != len(committed.splitlines()):
        found.append(f"{name}: {len(computed.splitlines())} lines, committed {len(committed.splitlines())}")
    return found


def check(out: Path) -> int:
    """Compute the summary and tables (no figures) and compare them with the files in ``out``.

    Numbers agree within 1e-9 + 1e-6 of the committed value (rounding-level figures such as
    1e-15 move with the library's kernels); everything else must be equal.
    """
    result, tables_md = compute(figures=False)
    committed = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    found = differences(json.loads(json.dumps(result, allow_nan=False)), committed)
    found += text_differences(tables_md, (out / "tables.md").read_text(encoding="utf-8"), "tables.md")
    if found:
        print(f"{PROGRAM}: {out} is out of date ({len(found)} differences; first: {found[0]}); "
              f"regenerate it: python scripts/reproduce_report.py --out {out}", file=sys.stderr)
        return 1
    print(f"{PROGRAM}: {out / 'summary.json'} and tables.md are current")
    return 0


def run(out: Path) -> dict:
    """Compute everything, then write every output into ``out``; returns the summary."""
    result, payloads = compute(figures=True)
    out.mkdir(parents=True, exist_ok=True)
    for name in OUTPUTS:
        _write_atomically(out / name, payloads[name])
    return result


def compute(figures: bool = True):
    """(summary, payloads by file name), or (summary, tables.md text) when ``figures`` is False."""
    import matplotlib

    matplotlib.use("Agg")
    import psm_model

    from psm_model.cli import Progress

    status = Progress(PROGRAM)
    started = time.perf_counter()

    def progress(message: str) -> None:
        """A stage message on stderr when it is a terminal; silent when piped."""
        status.line(f"[{time.perf_counter() - started:5.1f} s] {message}")

    progress("loading the full and simplified models")
    full = psm_model.load_model("full", params="rbe501")  # the report's set, by name
    simplified = psm_model.load_model("simplified", params="rbe501")
    progress("crown IK (Figs. 6-8)")
    crown = crown_ik(full, simplified)
    progress("the report's crown preset")
    report = report_crown(full, simplified)
    progress("inverse dynamics and forward simulation (Figs. 9, 10, 14)")
    dyn = dynamics(full, simplified)
    progress("tables")
    tab = tables(full, simplified)
    result = summary(crown, report, dyn, tab, full)
    if not figures:
        progress(f"done in {time.perf_counter() - started:.1f} s")
        return result, tables_markdown(tab, result["tables"])
    progress("figures")
    payloads = {
        "fig06_08_crown_ik.png": figure_crown(crown, full, simplified),
        "crown_report_preset.png": figure_report_crown(report, full),
        "fig10_efforts_circle_line.png": figure_efforts(dyn),
        "fig09_14_simulated_tracking.png": figure_tracking(dyn, full),
    }
    payloads["tables.md"] = tables_markdown(tab, result["tables"]).encode()
    payloads["summary.json"] = (json.dumps(result, indent=1, allow_nan=False) + "\n").encode()
    progress(f"done in {time.perf_counter() - started:.1f} s")
    return result, payloads


def main(argv=None) -> int:
    args = get_argument_parser().parse_args(argv)
    out = args.out
    if out.exists() and not out.is_dir():
        print(f"{PROGRAM}: error: --out {str(out)!r} exists and is not a folder", file=sys.stderr)
        return 2
    from psm_model.errors import PsmModelError

    started = time.perf_counter()
    try:
        if args.check:
            return check(out)
        result = run(out)
    except (PsmModelError, OSError) as error:
        print(f"{PROGRAM}: error: {error}", file=sys.stderr)
        return 2
    crown, preset = result["crown_default"], result["crown_report_preset"]
    print(f"{PROGRAM}: crown: {crown['samples']} samples, iterative IK tip residual "
          f"{crown['tip_position_residual_max_m']['simplified']:.2g} m (simplified), "
          f"{crown['tip_position_residual_max_m']['full']:.2g} m (full, same joints)")
    print(f"{PROGRAM}: report crown preset: samples {preset['unreachable_runs']} outside the limits "
          f"({', '.join(preset['unreachable_reasons'])}), "
          f"largest pitch needed {preset['largest_pitch_needed_rad']:.4g} rad")
    for name in ("crown", "circle", "line"):
        entry = result["simulation"][name]
        leaves = entry["feedforward_tip_error_exceeds_1e-3_m_at_s"]
        print(f"{PROGRAM}: {name}: computed-torque tip error max "
              f"{entry['computed_torque']['tip_position_error_max_m']:.2g} m; feedforward alone "
              + ("stays within 1 mm" if leaves is None else f"leaves 1 mm at t = {leaves:.3g} s"))
    print(f"{PROGRAM}: report M7 with the printed M67 misses the tip by "
          f"{result['tables']['report_M7_printed_M67_tip_miss_m'] * 1000:.4g} mm")
    print(f"{PROGRAM}: wrote {len(OUTPUTS)} files to {out} in {time.perf_counter() - started:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
