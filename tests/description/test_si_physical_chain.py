"""The PSM Si full model (model:=full arm:=si): the parallelogram of the controller's gravity
file PSM_Si_physical.json, closed exactly on the Si's DH frames, and the ``si-saw`` set whose
gravity efforts are the controller's.

References: the simplified Si model (the DH serial chain, a different tree), the file's own
row frames (``saw_gc.row_frames``), the controller's efforts both as psm-model computes them
(``saw_gc.controller_efforts``) and from tests/saw/reference.py (written from the file's
semantics: the complex-step gradient of the potential), and the hand-written POE backend.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import psm_model
from helpers import assert_close
from psm_model.backends.registry import available_backends
from psm_model.description.parameter_files import load_parameter_set
from psm_model.description.params import PARALLELOGRAM_BODIES
from psm_model.description.saw_gc import controller_efforts, read_gravity_file, row_frames
from psm_model.description.variant import Variant
from tests.saw import reference
from tests.saw.support import PITCHES, arm_samples, closed_copy, saw_file

SI_BARS = ("pitch1_bar_link", "pitch2_bar_link", "pitch3_bar_link")
#: Every frame the simplified Si model shares with the full one (the DH frames and the tip).
SHARED_FRAMES = ("yaw_link", "insertion_link", "roll_link", "wrist_pitch_link", "wrist_yaw_link", "jaw_link",
                 "tool_cp_link", "tool_tip_link")
#: Largest |si-saw - controller| on yaw [N m], pitch [N m], insertion [N], measured 2.5e-6,
#: 2.6e-6, 1.9e-5 on 1,000 configurations at the three mounting pitches: the file's rounded angles
#: (pitch angles summing to -3e-6 rad, 1.570796327 for pi/2) tilt its axes off the exactly closed
#: chain; 0.637 kg * 9.81 m/s^2 * 3e-6 rad alone is 1.9e-5 N on insertion.
ROUNDING = np.array([3e-6, 3e-6, 2.2e-5])


def _samples(psm, count: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    lower, upper = np.asarray(psm.lower_limits), np.asarray(psm.upper_limits)
    return lower + rng.random((count, psm.nq)) * (upper - lower)


@pytest.fixture(scope="module")
def si_full():
    return psm_model.load_model("full", arm="si", params="rbe501")


def test_si_full_model_has_the_three_bars(si_full):
    assert set(SI_BARS) <= set(PARALLELOGRAM_BODIES)
    links = set(si_full.link_names)
    assert set(SI_BARS) <= links
    assert not links & {"back_bar_link", "front_bar_link", "bottom_bar_link", "top_bar_link", "carrier_link"}
    assert si_full.nq == 7 and si_full.mimic_map.matrix.shape == (9, 7)


def test_frames_are_the_simplified_si_models(si_full):
    # the chain closes exactly (derived pivot, third bar turning by exactly pitch), so the DH
    # frames agree to floating-point rounding: a few 1e-16 on 1,000 configurations
    simplified = psm_model.load_model("simplified", arm="si", params="rbe501")
    q = _samples(si_full, 1_000, seed=21)
    for frame in SHARED_FRAMES:
        assert_close(si_full.forward_kinematics(q, frame), simplified.forward_kinematics(q, frame), atol=2e-15,
                     what=f"{frame} full vs simplified Si")
    # the first and third bars turn with pitch: their axes are pitch_link's at every pitch
    for bar in ("pitch1_bar_link", "pitch3_bar_link"):
        assert_close(np.asarray(si_full.forward_kinematics(q, bar))[:, :3, :3],
                     np.asarray(simplified.forward_kinematics(q, "pitch_link"))[:, :3, :3], atol=1e-15,
                     what=f"{bar} axes vs pitch_link's")


def test_the_loop_closes_through_the_rcm(si_full):
    # the RCM seen from the third bar is a fixed point of its frame; the second bar keeps its
    # orientation in yaw_link; the third bar's point at the RCM stays at yaw_link's origin
    q = _samples(si_full, 500, seed=22)
    yaw = np.asarray(si_full.forward_kinematics(q, "yaw_link"))
    bars = {bar: np.linalg.inv(yaw) @ np.asarray(si_full.forward_kinematics(q, bar)) for bar in SI_BARS}
    rcm_in_bar3 = np.linalg.inv(bars["pitch3_bar_link"][0])[:3, 3]
    points = np.einsum("nij,j->ni", bars["pitch3_bar_link"][:, :3, :3], rcm_in_bar3) + bars["pitch3_bar_link"][:, :3, 3]
    assert_close(points, np.zeros((len(q), 3)), atol=1e-15, what="the third bar's RCM point in yaw_link")
    assert_close(bars["pitch2_bar_link"][:, :3, :3], bars["pitch2_bar_link"][:1, :3, :3], atol=1e-15,
                 what="second bar orientation")
    # the four vertices: P1, vertex 2, vertex 3 and the RCM are a parallelogram at every pitch
    side = bars["pitch2_bar_link"][:, :3, 3] - bars["pitch1_bar_link"][:, :3, 3]
    assert_close(bars["pitch3_bar_link"][:, :3, 3], side, atol=1e-15, what="vertex 3 (from the RCM) = vertex 2 - P1")


def test_the_chain_is_the_files_moved_along_the_yaw_axis(si_full):
    # the bars' vertex-to-vertex vectors are the file's rows (its lengths and first two angles),
    # to 3e-10 m: the file's 1.570796327 for pi/2 (3.4e-10 rad off) turns its frames; the file's
    # pivot sits 0.630 m along the yaw axis from psm-model's and 1.0e-6 m across it (its
    # -0.0712 m, rounded), its third row turned by its angle sum -3e-6 rad
    gc = read_gravity_file(saw_file("PSM_Si_physical.json"))
    q = _samples(si_full, 200, seed=23)
    rows = row_frames(gc, q[:, :3] @ np.array([[1, 0, 0], [0, 0, 0], [0, 1, 0], [0, -1, 0], [0, 1, 0],
                                                [0, 0, 0.5], [0, 0, 0.5]], dtype=float).T)
    bars = [np.asarray(si_full.forward_kinematics(q, bar)) for bar in SI_BARS]
    for k, what in ((0, "first bar"), (1, "second bar")):
        assert_close(bars[k + 1][:, :3, 3] - bars[k][:, :3, 3], rows[:, k + 3, :3, 3] - rows[:, k + 2, :3, 3],
                     atol=3e-10, what=f"{what} vector vs the file's rows")
    shift = bars[0][:, :3, 3] - rows[:, 2, :3, 3]
    axis = np.asarray(si_full.forward_kinematics(q, "yaw_link"))[:, :3, 2]
    along = np.einsum("ni,ni->n", shift, axis)
    assert_close(along, 0.2913 + 0.346122 * math.cos(2.04193 - 1.83474), atol=1e-10, what="pivot shift along yaw")
    across = np.linalg.norm(shift - along[:, None] * axis, axis=1)
    assert np.all((across > 0.9e-6) & (across < 1.1e-6)), f"pivot shift across the yaw axis {across.max():.3g} m"
    # (the file's row frames have the bars' axes turned by pi about the pitch axis)
    angle = np.arccos(np.clip(np.einsum("ni,ni->n", rows[:, 4, :3, 0], -bars[2][:, :3, 0]), -1.0, 1.0))
    assert_close(angle, 3e-6, atol=2e-8, what="third row vs third bar angle [rad]")


@pytest.mark.parametrize("pitch", PITCHES)
def test_si_saw_gravity_is_the_controllers(pitch):
    path = saw_file("PSM_Si_physical.json")
    gc = read_gravity_file(path)
    psm = psm_model.load_model(Variant.make(model="full", arm="si", params="si-saw", mounting_pitch=pitch))
    q = arm_samples(1_000, seed=24)  # yaw, pitch, insertion inside the Si's limits; the instrument at 0
    ours = psm.gravity_torque(q)[:, :3]
    assert_close(ours, controller_efforts(gc, q, pitch), atol=ROUNDING, what="si-saw vs saw_gc")
    independent = reference.arm_gradient(reference.read_rows(path), q) @ reference.base_acceleration(pitch)
    assert_close(ours, independent, atol=ROUNDING, what="si-saw vs the test's reference")
    worst = np.abs(ours - independent).max(axis=0)
    assert np.all(worst > ROUNDING / 4), f"the file's rounding is gone ({worst}): tighten ROUNDING"


def test_si_saw_instrument_joints_move_little():
    # the controller ignores the instrument; si-saw's four 1 g links move the efforts by at most
    # 4 g * 9.81 * the wrist's 9.1 mm offset once the instrument joints move
    psm = psm_model.load_model("full", arm="si", params="si-saw")
    q = _samples(psm, 500, seed=25)
    at_zero = q.copy()
    at_zero[:, 3:] = 0.0
    delta = np.abs(psm.gravity_torque(q)[:, :3] - psm.gravity_torque(at_zero)[:, :3]).max()
    assert 1e-6 < delta < 4e-3 * 9.81 * 0.0091, delta


def test_si_saw_set_is_the_files_masses():
    gc = read_gravity_file(saw_file("PSM_Si_physical.json"))
    links = load_parameter_set("si-saw").links
    assert_close(links["yaw_link"].mass, gc.rows[0].mass, atol=1e-15, what="yaw mass")
    assert_close(links["pitch_link"].mass, sum(row.mass for row in gc.rows[2:5]), atol=1e-12, what="pitch mass")
    total = sum(links[name].mass for name in ("insertion_link", "roll_link", "wrist_pitch_link", "wrist_yaw_link",
                                              "jaw_link"))
    assert_close(total, gc.rows[6].mass, atol=1e-12, what="insertion stage and instrument mass")
    # the bars carry the file's bar masses
    psm = psm_model.load_model("full", arm="si", params="si-saw")
    masses = {name: psm.full_model.inertias[psm.full_model.getJointId(joint)].mass
              for name, joint in zip(SI_BARS, ("pitch", "pitch2_bar", "pitch3_bar"))}
    assert_close([masses[bar] for bar in SI_BARS], [row.mass for row in gc.rows[2:5]], atol=1e-12, what="bar masses")


@pytest.mark.parametrize("backend", ["poe", "mujoco"])
def test_other_backends_agree_on_the_si_chain(backend):
    # the hand-written POE module and MuJoCo (mimics as equality constraints) read the same URDF
    if backend not in available_backends():
        pytest.skip(f"backend {backend} not installed")
    variant = Variant.make(model="full", arm="si", params="si-saw", mounting_pitch=-math.pi / 4)
    pin_model, other = psm_model.load_model(variant), psm_model.load_model(variant, backend=backend)
    q = _samples(pin_model, 200, seed=26)
    assert_close(other.gravity_torque(q), pin_model.gravity_torque(q), atol=1e-12, what=f"{backend} vs Pinocchio gravity")
    assert_close(other.forward_kinematics(q), pin_model.forward_kinematics(q), atol=1e-12, what=f"{backend} vs Pinocchio tip")


def test_derivation_reproduces_the_shipped_set_and_closes_without_the_rounding(tmp_path):
    from psm_model.identification.si_saw import derive

    masses, centres, residual = derive(read_gravity_file(saw_file("PSM_Si_physical.json")))
    links = load_parameter_set("si-saw").links
    for link, centre in centres.items():
        assert_close(links[link].com, centre, atol=1e-12, what=f"{link} com vs the derivation")
        assert_close(links[link].mass, masses[link], atol=1e-15, what=f"{link} mass")
    assert 1e-6 < residual < ROUNDING.max(), residual
    # with the file's rounding repaired (tests/saw/support.closed_copy), the same derivation is
    # exact: measured 1.1e-14 N m
    _, _, closed = derive(read_gravity_file(closed_copy(saw_file("PSM_Si_physical.json"), tmp_path)))
    assert closed < 1e-12, f"closed file residual {closed:.3g} N m"


def test_the_bars_follow_the_xacros_rule():
    # each bar: the fraction (file bar mass / 5.106) of pitch_link's mass and inertia, its centre
    # of mass where pitch_link's is at zero joints, its axes pitch_link's there (what the
    # identification regressor assumes of PARALLELOGRAM_BODIES)
    full = psm_model.load_model("full", arm="si", params="si-saw")
    simplified = psm_model.load_model("simplified", arm="si", params="si-saw")
    entry = load_parameter_set("si-saw").links["pitch_link"]
    pitch = np.asarray(simplified.forward_kinematics(np.zeros(7), "pitch_link"))
    centre = pitch[:3, :3] @ entry.com + pitch[:3, 3]
    fractions = np.array([1.005, 2.060, 2.041]) / 5.106
    for bar, joint, fraction in zip(SI_BARS, ("pitch", "pitch2_bar", "pitch3_bar"), fractions):
        pose = np.asarray(full.forward_kinematics(np.zeros(7), bar))
        inertia = full.full_model.inertias[full.full_model.getJointId(joint)]
        assert_close(pose[:3, :3], pitch[:3, :3], atol=1e-15, what=f"{bar} axes at zero")
        assert_close(pose[:3, :3] @ inertia.lever + pose[:3, 3], centre, atol=1e-15, what=f"{bar} centre of mass")
        assert_close(inertia.mass, fraction * entry.mass, atol=1e-12, what=f"{bar} mass")
        assert_close(inertia.inertia, fraction * entry.inertia, atol=1e-15, what=f"{bar} rotational inertia")
