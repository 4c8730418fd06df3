"""The RBE501 report's S and M tables (sections 3.1.2 and 3.1.3), regenerated from a model.

What is computed, all at zero joints in rcm_link (the space frame), from a model of the
rendered URDF (any :class:`psm_model.backends.RobotModel`):

- the space screw axis of each joint, angular part first (Lynch & Park): ``S_i = (w_i, v_i)``
  with ``v_i = -w_i x p_i`` (``p_i`` a point on the axis) for a revolute joint and
  ``(0, axis)`` for the prismatic one. It is read off the WORLD frame Jacobian at q = 0 (linear
  part first there, so the halves are swapped): column i of the Jacobian of a body that joint i
  moves. In the full model that column is the *effective* screw of ``pitch`` through the
  parallelogram (a rotation about the RCM axis), not the back bar's own axis.
- the home poses M of the tool tip (3.1.3) and of the wrist-yaw frame (3.1.2's end effector).

``scripts/model_tables.py`` prints :func:`tables` (pasted into docs/model.md, which a test keeps
in step); ``scripts/reproduce_report.py`` compares these tables with the report's printed ones.
Lengths in metres.
"""

from __future__ import annotations

import numpy as np

from psm_model.constants import DEFAULT_TOOL, PSM_JOINTS

COLUMNS = PSM_JOINTS
ROWS = ("w_x", "w_y", "w_z", "v_x", "v_y", "v_z")
POSE_ROWS = ("x", "y", "z", "")
POSE_COLUMNS = ("x axis", "y axis", "z axis", "origin")


def space_screws(psm) -> np.ndarray:
    """Space screw axes at q = 0, 6 x 7, rows (w, v), columns in joint order.

    Columns 1..6 from the tool tip's WORLD Jacobian, column 7 (jaw) from the jaw link's.
    """
    zero = np.zeros(psm.nq)
    tip = psm.frame_jacobian(zero, "tool_tip_link", "WORLD")
    jaw = psm.frame_jacobian(zero, "jaw_link", "WORLD")
    jacobian = tip.copy()
    jacobian[:, 6] = jaw[:, 6]
    return np.vstack([jacobian[3:], jacobian[:3]])  # Pinocchio (v, w) -> (w, v)


def tip_z_screw(psm) -> np.ndarray:
    """The screw of a rotation about the tip's z axis at q = 0 (the report's 3.1.3 S7), (w, v)."""
    home = psm.forward_kinematics(np.zeros(psm.nq), "tool_tip_link")
    w, p = home[:3, 2], home[:3, 3]
    return np.concatenate([w, -np.cross(w, p)])


def _number(x: float) -> str:
    x = 0.0 if abs(x) < 5e-13 else float(x)
    return f"{x:.4f}".rstrip("0").rstrip(".") if x != int(x) else f"{int(x)}"


def markdown_matrix(matrix: np.ndarray, row_names, column_names) -> str:
    """A markdown table of a matrix with named rows and columns."""
    lines = ["| | " + " | ".join(column_names) + " |", "|---" * (len(column_names) + 1) + "|"]
    for name, row in zip(row_names, matrix):
        lines.append(f"| {name} | " + " | ".join(_number(x) for x in row) + " |")
    return "\n".join(lines)


def tables(model: str = "full", tool: str = DEFAULT_TOOL) -> str:
    """All tables as one markdown string, for a variant of the packaged PSM."""
    from psm_model.backends import load_model

    psm = load_model(model, tool=tool)
    zero = np.zeros(psm.nq)
    screws = space_screws(psm)
    with_tip = np.column_stack([screws, tip_z_screw(psm)])
    out = [
        f"Model `{model}`, tool {tool}; space frame rcm_link; q = 0; lengths in m.",
        "",
        "Space screw axes S (angular part first):",
        "",
        markdown_matrix(with_tip, ROWS, [*COLUMNS, "tip z"]),
        "",
        "M, the tool tip at q = 0 (report 3.1.3):",
        "",
        markdown_matrix(psm.forward_kinematics(zero, "tool_tip_link"), POSE_ROWS, POSE_COLUMNS),
        "",
        "The wrist-yaw frame at q = 0 (report 3.1.2's end effector):",
        "",
        markdown_matrix(psm.forward_kinematics(zero, "wrist_yaw_link"), POSE_ROWS, POSE_COLUMNS),
    ]
    return "\n".join(out) + "\n"
