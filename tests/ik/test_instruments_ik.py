"""IK for every catalogued instrument, both target frames and both arms, checked through the
modified-DH rows of the tool files (tests/instrument_reference.py), not through the URDF.

- closed form (the 51 standard wrists): poses built from the reference chain at seeded random
  joints are solved back to those joints and to the same poses (1e-12 on the poses);
- iterative (the snake-like wrists, which the closed form refuses): the same round trip within
  the method's tolerance;
- ``psm-ik circle --tool PART --frame cp`` for every part: the joints it writes reproduce the
  circle's targets through the reference chain.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from helpers import assert_close
from instrument_reference import ARMS, SNAKE_PARTS, file_limits, reference_frames, tool_file
from psm_model import DescriptionError, load_model, trajectory
from psm_model.description.instruments import available_instruments, get_instrument
from psm_model.ik import IterativeOptions, geometry_of, solve_path, solve_pose
from psm_model.io import read_joint_trajectory

STANDARD = [part for part in available_instruments() if part.split("-")[0] not in SNAKE_PARTS]
SNAKES = sorted(SNAKE_PARTS)
FRAMES = ("tool_tip_link", "tool_cp_link")
POSE_TOL = 1e-12
#: Joints that the closed form must give back, away from the wrist singularity [rad, m].
JOINT_TOL = 1e-9


def _sample(entry, arm, rng, count):
    """Joints within the file's limits, inserted at least 5 cm (one wrist branch), wrist
    joints 0.05 rad inside their limits (well-conditioned), roll principal."""
    lower, upper = file_limits(entry, arm)
    lower, upper = lower[:6].copy(), upper[:6].copy()
    lower[2] = 0.05
    lower[4:6] += 0.05
    upper[4:6] -= 0.05
    q = rng.uniform(lower, upper, size=(count, 6))
    q[:, 3] = rng.uniform(-math.pi + 0.01, math.pi - 0.01, size=count)
    return q


def _poses(entry, arm, q, frame):
    return np.array([reference_frames(entry, arm, qk)[frame] for qk in q])


@pytest.mark.parametrize("part", STANDARD)
def test_closed_form_round_trip_every_instrument(part, psm_loader, rng):
    entry = tool_file(part)
    psm = psm_loader("full", part)
    q = _sample(entry, "classic", rng, 10)
    for frame in FRAMES:
        targets = _poses(entry, "classic", q, frame)
        result = solve_pose(geometry_of(psm, frame), targets)
        assert result.ok, result.reasons
        assert_close(result.q, q, atol=JOINT_TOL, what=f"{part} {frame}: joints back")
        assert_close(_poses(entry, "classic", result.q, frame), targets, atol=POSE_TOL,
                     what=f"{part} {frame}: poses through the tool file's DH rows")


@pytest.mark.parametrize("part", ["400006", "420006", "410298", "400205"])
def test_the_measured_offsets_are_the_instruments(part, psm_loader):
    """The closed form's lengths, measured from the model, are the catalogue's (roll d - 0.4318,
    the wrist-yaw row's a, 0.0102 / 0 for the tip / cp frames); only the stapler's cp frame is
    turned relative to the tip row's axes."""
    instrument = get_instrument(part)
    psm = psm_loader("full", part)
    tip, cp = geometry_of(psm, "tool_tip_link"), geometry_of(psm, "tool_cp_link")
    for geometry in (tip, cp):
        assert_close(geometry.shaft_offset, instrument.shaft_length - 0.4318, atol=1e-15, what="shaft offset")
        assert_close(geometry.pitch_to_yaw, instrument.pitch_to_yaw, atol=1e-15, what="pitch to yaw")
    assert_close([tip.yaw_to_tip, cp.yaw_to_tip], [0.0102, 0.0], atol=1e-15, what="yaw to target")
    if part == "410298":
        assert cp.tip_rotation_matrix is not None and tip.tip_rotation_matrix is not None
    else:
        assert cp.tip_rotation_matrix is None and tip.tip_rotation_matrix is None


@pytest.mark.parametrize("part", ["420006", "410298", "400093"])
def test_closed_form_on_the_si_arm(part, rng):
    entry = tool_file(part)
    psm = load_model("simplified", tool=part, arm="si", params="rbe501")
    q = _sample(entry, "si", rng, 10)
    assert_close(geometry_of(psm).upper_limits[:3], ARMS["si"]["upper"], atol=0, what="si limits")
    for frame in FRAMES:
        targets = _poses(entry, "si", q, frame)
        result = solve_pose(geometry_of(psm, frame), targets)
        assert result.ok, result.reasons
        assert_close(result.q, q, atol=JOINT_TOL, what=f"si {part} {frame}: joints back")


@pytest.mark.parametrize("part", SNAKES)
def test_snake_wrists_by_the_iterative_method(part, psm_loader, rng):
    """The closed form refuses the snake wrist (saying so); the iterative method (also the
    default for them) reaches poses of both frames built from the tool file's rows."""
    entry = tool_file(part)
    psm = psm_loader("full", part)
    with pytest.raises(DescriptionError, match="iterative"):
        geometry_of(psm, "tool_cp_link")
    q = _sample(entry, "classic", rng, 6)
    options = IterativeOptions(position_tolerance=1e-12, orientation_tolerance=1e-12)
    for frame in FRAMES:
        targets = _poses(entry, "classic", q, frame)
        result = solve_path(psm, targets, options=options, frame=frame)
        assert result.method == "iterative"
        assert result.ok, result.reasons
        achieved = _poses(entry, "classic", result.q, frame)
        assert_close(achieved[:, :3, 3], targets[:, :3, 3], atol=1e-12, what=f"{part} {frame}: positions")
        assert_close(achieved[:, :3, :3], targets[:, :3, :3], atol=1e-11, what=f"{part} {frame}: rotations")


@pytest.mark.parametrize("part", available_instruments())
def test_psm_ik_circle_at_the_control_point_for_every_part(part, tmp_path, capsys):
    """``psm-ik circle --tool PART --frame cp`` (few samples): the joints reproduce the circle's
    targets through FK built from the part's DH rows (closed form to 1e-12; the snake wrists,
    solved iteratively to the default 1e-11 tolerance, to 1e-10)."""
    from psm_model.cli.ik import main

    out = tmp_path / "j.csv"
    assert main(["circle", "--tool", part, "--frame", "cp", "--samples", "12", "-o", str(out)]) == 0
    summary = capsys.readouterr().out
    snake = part.split("-")[0] in SNAKE_PARTS
    assert ("iterative" if snake else "closed-form") + " pose IK of tool_cp_link" in summary
    joints = read_joint_trajectory(out)
    path = trajectory.circle(samples=12)
    achieved = _poses(tool_file(part), "classic", joints.q, "tool_cp_link")
    tolerance = 1e-10 if snake else POSE_TOL
    assert_close(achieved[:, :3, 3], path.position, atol=tolerance, what=f"{part}: circle positions")
    assert_close(achieved[:, :3, :3], path.rotation, atol=tolerance, what=f"{part}: circle orientations")


def test_the_default_frame_is_the_tip_and_cp_is_0_0102_m_closer(tmp_path, capsys):
    """Without --frame the targets are tool_tip_link poses (as before); solved at the control
    point, the same circle puts tool_tip_link 0.0102 m further along the target's z."""
    from psm_model.cli.ik import main

    tip, cp = tmp_path / "tip.csv", tmp_path / "cp.csv"
    assert main(["circle", "--samples", "5", "-o", str(tip)]) == 0
    assert main(["circle", "--samples", "5", "--frame", "cp", "-o", str(cp)]) == 0
    capsys.readouterr()
    q_tip, q_cp = read_joint_trajectory(tip).q, read_joint_trajectory(cp).q
    entry = tool_file("400006")
    assert_close(_poses(entry, "classic", q_tip, "tool_tip_link")[:, :3, 3], trajectory.circle(samples=5).position,
                 atol=POSE_TOL, what="default frame: tool tip")
    path = trajectory.circle(samples=5)
    assert_close(_poses(entry, "classic", q_cp, "tool_tip_link")[:, :3, 3],
                 path.position + 0.0102 * path.rotation[:, :, 2], atol=POSE_TOL,
                 what="cp joints: tip beyond the target")
    assert not np.allclose(q_cp, q_tip)


@pytest.mark.parametrize("method", ["closed-form", "iterative"])
def test_position_only_at_the_control_point(method, tmp_path, capsys):
    """--position-only --frame cp: tool_cp_link's position (through the tool file's rows) is
    the target's, for both methods (the closed form keeps the wrist straight)."""
    from psm_model.cli.ik import main

    out = tmp_path / "j.csv"
    assert main(["line", "--samples", "9", "--tool", "410298", "--frame", "cp", "--position-only",
                 "--method", method, "-o", str(out)]) == 0
    capsys.readouterr()
    achieved = _poses(tool_file("410298"), "classic", read_joint_trajectory(out).q, "tool_cp_link")[:, :3, 3]
    assert_close(achieved, trajectory.line(samples=9).position, atol=1e-10, what=f"{method} cp positions")
