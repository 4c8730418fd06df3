"""The RBE501 report's results recomputed from this project's model (scripts/reproduce_report.py).

Each step is one of the report's results, as plain data for :mod:`psm_model.validation.report_summary`
(the JSON summary and tables.md) and :mod:`psm_model.validation.report_figures` (the PNGs):
the crown through the report's iterative IK (Figs. 6-8), the report's crown preset, the efforts
and their forward simulation (Figs. 9, 10, 14), and the S and M tables (sections 3.1-3.2).
Lengths [m], angles [rad], efforts [N m; N for insertion], masses [kg], inertias [kg m^2].
"""

from __future__ import annotations

from typing import Any

import numpy as np

#: The computed-torque tip error bound the project asserts [m].
TIP_ERROR_BOUND = 1e-6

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
    from psm_model import ik, trajectory
    from psm_model.backends import load_model
    from psm_model.backends.poe import PoeModel
    from psm_model.derivatives import JointReference
    from psm_model.inverse_dynamics import effort_profile, gravity_efforts
    from psm_model.simulation import simulate_tracking

    poe = PoeModel.from_urdf(full.urdf_path, gravity=full.gravity)
    paths = {}
    for name in ("crown", "circle", "line"):
        make: Any = trajectory.PATHS[name]
        path = make()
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
    weightless = load_model("full", params="rbe501", gravity=(0.0, 0.0, 0.0))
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
    bodies: dict[int, str] = {}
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

