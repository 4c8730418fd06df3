"""The key numbers of scripts/reproduce_report.py as JSON, tables.md, and the ``--check`` comparisons.

:func:`summary` turns :mod:`psm_model.validation.report_results`' results into JSON-ready
numbers; :func:`tables_markdown` writes tables.md; :func:`differences` and
:func:`text_differences` say where a fresh run differs from committed files (numbers within
1e-9 + 1e-6 relative, everything else exactly).
"""

from __future__ import annotations

import re

import numpy as np

from psm_model.validation.report_results import TIP_ERROR_BOUND, _floats


def _first_exceeding(result, distance: float):
    beyond = np.flatnonzero(result.tip_position_error > distance)
    return float(result.t[beyond[0]]) if beyond.size else None


def _runs(rows) -> list[list[int]]:
    """Consecutive runs of indices as [first, last] pairs."""
    runs: list[list[int]] = []
    for r in rows:
        if runs and r == runs[-1][1] + 1:
            runs[-1][1] = int(r)
        else:
            runs.append([int(r), int(r)])
    return runs


def summary(crown, report, dyn, tab, full, version: str) -> dict:
    """The key numbers, JSON-ready (``version``: psm_model's, recorded as ``psm_model_version``)."""
    efforts, simulation = efforts_and_simulation_summary(dyn)
    return {
        "generated_by": "scripts/reproduce_report.py",
        "psm_model_version": version,
        "model": {"tool": "400006", "params": "rbe501", "gravity_m_per_s2": _floats(full.gravity),
                  "limits_lower": _floats(full.lower_limits), "limits_upper": _floats(full.upper_limits)},
        "crown_default": crown_summary(crown),
        "crown_report_preset": report_crown_summary(report, full),
        "efforts": efforts,
        "simulation": simulation,
        "tip_error_bound_m": TIP_ERROR_BOUND,
        "tables": tables_summary(tab),
    }


def crown_summary(crown) -> dict:
    """The default crown (Figs. 6-8): residuals [m, rad], joint gap to the closed form, iterations."""
    iterative, cold, path = crown["iterative"], crown["cold"], crown["path"]
    return {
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
    }


def report_crown_summary(report, full) -> dict:
    """The report's crown preset: the unreachable samples, the pitch [rad] they need, the printed equation."""
    closed = report["closed"]
    failed = closed.failed_rows
    theta = np.degrees(report["theta"][failed])
    return {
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


def efforts_and_simulation_summary(dyn) -> tuple[dict, dict]:
    """(efforts [N m; N], simulation metrics) per path, the gravity at home and the weightless line."""
    from psm_model.constants import PSM_JOINTS

    efforts: dict[str, object] = {"units": "N m; N for insertion"}
    simulation: dict[str, object] = {}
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
    return efforts, simulation


def tables_summary(tab) -> dict:
    """The S and M tables and their gaps to the report's printed ones [m; rotation entries], the inertias."""
    return {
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

