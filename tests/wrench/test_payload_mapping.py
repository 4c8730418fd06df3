"""Payload from synthetic runs (the efforts of a set with the load merged into the link's
inertia, by Pinocchio's RNEA: independent of the point-mass regressor), the wrench map, and
the real free-space logs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

import psm_model
from helpers import assert_close
from psm_model.description.params import resolve_parameter_set
from psm_model.wrench import WrenchEstimator, WrenchMapper, estimate_payload, fit_free_location, read_recording

LOGS = Path(__file__).resolve().parents[2].parent / "shared" / "reference" / "dvrk_logs"


def _with_point_mass(path: Path, link: str, mass: float, local_point) -> Path:
    """wpi2018 with a point mass merged into ``link`` (mass, centre of mass, inertia about it)."""
    document = yaml.safe_load(resolve_parameter_set("wpi2018").read_text())
    entry = document["links"][link]
    m0, c0 = entry["mass"], np.array(entry["com"])
    p = np.asarray(local_point, dtype=float)
    total = m0 + mass
    com = (m0 * c0 + mass * p) / total
    names = ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
    i = entry["inertia"]
    inertia = np.array([[i["ixx"], i["ixy"], i["ixz"]], [i["ixy"], i["iyy"], i["iyz"]], [i["ixz"], i["iyz"], i["izz"]]])

    def shift(m, d):  # parallel axis: inertia of a point mass m at offset d
        return m * (d @ d * np.eye(3) - np.outer(d, d))

    inertia = inertia + shift(m0, c0 - com) + shift(mass, p - com)
    entry.update(mass=float(total), com=[float(x) for x in com],
                 inertia={k: float(inertia[a, b]) for k, (a, b) in zip(names, [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)])})
    path.write_text(yaml.safe_dump(document))
    return path


def _excitation(count=2000, rate=200.0):
    t = np.arange(count) / rate
    mid = np.array([0.0, 0.0, 0.12, 0.0, 0.0, 0.0, 0.3])
    amp = np.array([0.5, 0.4, 0.04, 0.8, 0.5, 0.5, 0.2])
    w = 2 * np.pi * np.array([0.11, 0.17, 0.13, 0.19, 0.23, 0.29, 0.07])
    return t, mid + amp * np.sin(w * t[:, None]), amp * w * np.cos(w * t[:, None]), -amp * w ** 2 * np.sin(w * t[:, None])


@pytest.mark.parametrize("mass", [0.105, 0.205])
def test_payload_on_a_synthetic_run_within_5_percent(tmp_path, mass):
    nominal = psm_model.load_model("simplified", params="wpi2018")
    point = np.array([0.0, 0.0, 0.535])
    from psm_model.wrench.payload import link_point

    local = link_point(nominal, "pitch_link", point)
    loaded = psm_model.load_model("simplified", params=str(_with_point_mass(tmp_path / "p.yaml", "pitch_link", mass, local)))
    t, q, v, a = _excitation()
    rng = np.random.default_rng(11)
    measured = np.asarray(loaded.rnea(q, v, a)) + rng.normal(0.0, [0.0116, 0.0081, 0.0486, 5e-4, 8e-4, 7e-4, 6e-4], q.shape)
    residual = measured - np.asarray(nominal.rnea(q, v, a))
    estimate = estimate_payload(nominal, q, residual, "pitch_link", point, v, t)
    assert abs(estimate.mass_kg - mass) <= 0.05 * mass, f"{estimate.mass_kg:.4f} kg for {mass} kg"
    assert 0 < estimate.uncertainty_kg < 0.05 * mass
    free = fit_free_location(nominal, q, residual, "pitch_link")
    assert not free.separable and "mass x lever" in free.message
    assert_close(np.linalg.norm(free.first_moment), mass * np.linalg.norm(local), rtol=0.05,
                 what="first moment [kg m]")


def test_the_point_mass_regressor_is_the_loaded_models_extra_effort(tmp_path):
    """rnea(loaded) - rnea(nominal) = m J_c^T (a_c - g) along a smooth run (a_c by numpy.gradient)."""
    from psm_model.wrench.payload import link_point, point_mass_regressor

    nominal = psm_model.load_model("simplified", params="wpi2018")
    mass, local = 0.3, link_point(nominal, "pitch_link", [0.01, -0.02, 0.4])
    loaded = psm_model.load_model("simplified", params=str(_with_point_mass(tmp_path / "p.yaml", "pitch_link", mass,
                                                                            local)))
    t, q, v, a = _excitation(count=400, rate=1000.0)
    extra = np.asarray(loaded.rnea(q, v, a)) - np.asarray(nominal.rnea(q, v, a))
    predicted = mass * point_mass_regressor(nominal, q, "pitch_link", local, v, t)
    inner = slice(2, -2)  # numpy.gradient is first order at the ends
    assert_close(predicted[inner], extra[inner], atol=2e-5, rtol=1e-4, what="point-mass effort [N m; N]")
    static = mass * point_mass_regressor(nominal, q, "pitch_link", local)
    assert_close(static, np.asarray(loaded.gravity_torque(q)) - np.asarray(nominal.gravity_torque(q)), atol=1e-10,
                 what="point-mass gravity effort [N m; N]")


def test_the_map_inverts_j_transpose_and_flags_a_singular_pose():
    arm = psm_model.load_model("simplified", params="wpi2018")
    mapper = WrenchMapper(arm, damping=0.0)
    rng = np.random.default_rng(3)
    q = arm.random_configuration(rng, size=20)
    q[:, 2] = rng.uniform(0.08, 0.2, 20)  # the tool well past the RCM
    wrench = rng.normal(0.0, [2, 2, 2, 0.02, 0.02, 0.02], (20, 6))
    full = np.asarray(arm.frame_jacobian(q, frame="tool_cp_link"))
    tau = np.einsum("nij,ni->nj", full, wrench)
    mapped = mapper.map(q, tau)
    ok = mapped.observable
    assert ok.sum() >= 15
    assert_close(mapped.wrench[ok], wrench[ok], atol=1e-8, what="wrench from J^T w [N; N m]")
    at_rcm = np.array([0.1, 0.2, 0.0, 0.3, 0.0, 0.0, 0.3])  # the tool at the RCM: lateral forces unseen
    single = mapper.map(at_rcm, np.ones(7))
    assert not single.observable and single.sigma_min < mapper.threshold


@pytest.mark.skipif(not LOGS.is_dir(), reason=f"the dVRK logs are not available: {LOGS}")
def test_real_free_space_force_is_under_1_newton_rms_causal():
    """2019 log (wpi2018 was fitted on 2018): observer at its default gain, beside pinv(J^T) tau."""
    arm = psm_model.load_model("simplified", params="wpi2018")
    rec = read_recording(LOGS / "wpi_psm_excitation1_2019.csv")
    estimator = WrenchEstimator(arm, arm.variant.parameter_set.actuation)
    series = estimator.run(rec.t, rec.q, rec.v, rec.effort)
    settled = slice(200, None)
    ours = float(np.sqrt(np.mean(np.sum(series.wrench[settled, :3] ** 2, axis=1))))
    controller = estimator.mapper.map(rec.q, rec.effort).wrench[settled, :3]
    theirs = float(np.sqrt(np.mean(np.sum(controller ** 2, axis=1))))
    assert ours <= 1.0, f"apparent free-space force {ours:.3f} N rms"
    assert theirs > 5.0 * ours, f"pinv(J^T) tau {theirs:.2f} N against ours {ours:.3f} N"
    # causal: the estimate up to a sample does not change when later samples change
    cut = 3000
    early = estimator.run(rec.t[:cut], rec.q[:cut], rec.v[:cut], rec.effort[:cut])
    assert_close(early.wrench, series.wrench[:cut], atol=1e-9, what="wrench on a truncated log")


@pytest.mark.skipif(not LOGS.is_dir(), reason=f"the dVRK logs are not available: {LOGS}")
def test_bands_from_2018_see_no_contact_in_the_2019_free_space_log():
    from psm_model.wrench import calibrate

    arm = psm_model.load_model("simplified", params="wpi2018")
    actuation = arm.variant.parameter_set.actuation
    first = read_recording(LOGS / "wpi_psm_excitation1_2018.csv")
    second = read_recording(LOGS / "wpi_psm_excitation1_2019.csv")
    bands, correction = calibrate(WrenchEstimator(arm, actuation), first.t, first.q, first.v, first.effort)
    series = WrenchEstimator(arm, actuation, bands=bands, correction=correction).run(
        second.t, second.q, second.v, second.effort)
    assert not series.contact.any(), f"{int(series.contact.sum())} samples in contact"
