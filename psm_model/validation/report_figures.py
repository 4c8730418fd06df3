"""The figures of scripts/reproduce_report.py, rendered to PNG bytes from :mod:`psm_model.validation.report_results`.

Figs. 6-8 (the crown IK), the report's crown preset, Fig. 10 (efforts) and Figs. 9 and 14
(simulated tracking). Needs matplotlib (and Pillow for the palette); positions in rcm_link [m].
"""

from __future__ import annotations

import io

import numpy as np

from psm_model.validation.report_results import TIP_ERROR_BOUND

#: Resolution of the PNGs (kept modest: the figures are committed).
DPI = 80
#: Samples drawn with the arm sketch in Fig. 7.
SKETCH_FRACTIONS = (0.0, 0.35, 0.7)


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
    figure = _figure(13.5, 8.4)
    grid = figure.add_gridspec(2, 3)
    _crown_paths(figure, grid, crown, full, simplified)
    _crown_convergence(figure, grid, crown)
    return _png(figure)


def _crown_paths(figure, grid, crown: dict, full, simplified) -> None:
    """The top row: Fig. 6 (the target crown about the RCM) and Figs. 7a, 7b (both models' arms and tips) [m]."""
    path, iterative = crown["path"], crown["iterative"]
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


def _crown_convergence(figure, grid, crown: dict) -> None:
    """The bottom row: Fig. 8 (pose error over iterations), the final residual per sample [m], the joints."""
    from psm_model.constants import ARM_JOINTS

    path, iterative, cold = crown["path"], crown["iterative"], crown["cold"]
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

