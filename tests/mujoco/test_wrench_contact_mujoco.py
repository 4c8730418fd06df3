"""psm_model.wrench on the MuJoCo plant with the whole actuation model (psm_model.simulation.mujoco_actuated):
the arm tracking a trajectory under a PD loop, masses and friction 10 % off the estimator's
set, a known wrench at tool_cp_link applied as J^T F, effort noise as the real log's."""

from __future__ import annotations

import numpy as np

from psm_model.actuation import channel_form

KP, KD = 400.0, 40.0
GAIN = 100.0


class _WithWrench:
    """The plant's actuation forces plus J(q)^T F(t) of the applied wrench, step by step."""

    def __init__(self, model, actuation, times, wrench_of_t):
        from psm_model.simulation.mujoco_actuated import ActuationForce

        self.actuation = ActuationForce(model, actuation)
        self.model, self.times, self.wrench_of_t, self.k = model, times, wrench_of_t, 0

    def force(self, q, v, dt):
        external = self.model.frame_jacobian(q, frame="tool_cp_link").T @ self.wrench_of_t(self.times[self.k])
        self.k += 1
        return self.actuation.force(q, v, dt) + external


def _run(plant_model, nominal, wrench_of_t, seed, duration=2.6):
    """t, q, v, measured efforts (with noise) and the applied wrench at 1 kHz."""
    from psm_model.simulation.mujoco_actuated import actuated_plant
    from psm_model.simulation.mujoco_plant import run

    from wrench.contact_sim import reference
    from wrench.test_estimator import NOISE

    plant_actuation = plant_model.variant.parameter_set.actuation
    actuation = nominal.variant.parameter_set.actuation
    times = np.arange(int(round(duration * 1000)) + 1) * 1e-3
    q_r, v_r, a_r = reference(times)
    feedforward = np.asarray(nominal.rnea(q_r, v_r, a_r)) + actuation.model_effort(nominal, q_r, v_r, a_r, times)
    rotor = channel_form(actuation).inertia
    gains = np.full(nominal.nq, KP), np.full(nominal.nq, KD)
    out = run(actuated_plant(plant_model, plant_actuation), nominal, times, q_r, v_r, feedforward, *gains,
              rotor_inertia=rotor, applied=_WithWrench(plant_model, plant_actuation, times, wrench_of_t))
    q, v = out["q"], out["v"]
    mass = np.asarray(nominal.mass_matrix(q)) + rotor
    tau = feedforward + np.einsum("nij,nj->ni", mass, KP * (q_r - q) + KD * (v_r - v))  # what run commanded
    tau = tau + np.random.default_rng(seed).normal(0.0, NOISE, tau.shape)
    return times, q, v, tau, np.array([wrench_of_t(s) for s in times])


def test_contact_on_the_mujoco_plant_with_the_whole_actuation(mujoco, tmp_path):
    from psm_model.wrench import WrenchEstimator, calibrate

    from wrench.contact_sim import load_pair
    from wrench.test_estimator import steps

    nominal, plant_model = load_pair(tmp_path)
    actuation = nominal.variant.parameter_set.actuation
    free = _run(plant_model, nominal, lambda s: np.zeros(6), seed=1)
    contact = _run(plant_model, nominal, steps, seed=2)
    bands, correction = calibrate(WrenchEstimator(nominal, actuation, gain=GAIN), *free[:4])
    series = WrenchEstimator(nominal, actuation, gain=GAIN, bands=bands, correction=correction).run(*contact[:4])
    t, applied = contact[0], contact[4]
    keep = t >= 0.1
    error = series.wrench[keep, :3] - applied[keep, :3]
    rms = float(np.sqrt(np.mean(np.sum(error ** 2, axis=1))))
    assert rms <= 0.5, f"force rms error {rms:.3f} N"
    truth = np.any(applied[:, :3] != 0, axis=1)
    for start, limit in zip(np.flatnonzero(np.diff(truth.astype(int)) == 1) + 1, (0.020, 0.040, 0.020)):
        delay = t[start + int(np.argmax(series.contact[start:]))] - t[start]
        assert series.contact[start:].any() and delay <= limit, f"contact at {t[start]:.3f} s seen after {delay:.3f} s"
    allowed = np.any(applied != 0, axis=1)  # a moment applied is a contact too (judged on forces, may show)
    for end in np.flatnonzero(np.diff(truth.astype(int)) == -1) + 1:
        allowed |= (t >= t[end]) & (t < t[end] + 5.0 / GAIN)
    false = series.contact & ~allowed & (t >= 5.0 / GAIN)
    assert not false.any(), f"false contact at t = {t[false][:5]} s ({int(false.sum())} samples); rms {rms:.3f} N"


def test_payload_on_the_mujoco_plant_through_psm_wrench(mujoco, tmp_path):
    """205 g merged into pitch_link at 0.535 m up the tool axis (the issue's spar load), the arm
    tracking under the PD loop with the whole actuation; psm-wrench payload on 200 Hz samples."""
    import json

    import psm_model
    from psm_model.cli.wrench import main
    from psm_model.constants import PSM_JOINTS
    from psm_model.wrench.payload import link_point

    from wrench.test_payload_mapping import _with_point_mass

    nominal = psm_model.load_model("simplified", params="wpi2018")
    mass = 0.205
    local = link_point(nominal, "pitch_link", [0.0, 0.0, 0.535])
    loaded = psm_model.load_model("simplified", params=str(_with_point_mass(tmp_path / "p.yaml", "pitch_link", mass,
                                                                            local)))
    t, q, _, tau, _ = _run(loaded, nominal, lambda s: np.zeros(6), seed=4, duration=6.0)
    every = slice(None, None, 5)
    header = ["t", *PSM_JOINTS] + [f"{j}_effort" for j in PSM_JOINTS]
    rows = np.column_stack([t[every], q[every], tau[every]])
    (tmp_path / "run.csv").write_text(",".join(header) + "\n" + "\n".join(",".join(f"{x:.17g}" for x in r)
                                                                           for r in rows) + "\n")
    assert main(["payload", str(tmp_path / "run.csv"), "--link", "pitch_link", "--at", "0", "0", "0.535",
                 "--json", str(tmp_path / "p.json")]) == 0
    report = json.loads((tmp_path / "p.json").read_text())
    assert abs(report["mass_kg"] - mass) <= 0.05 * mass, report
    assert 0 < report["uncertainty_kg"] < 0.05 * mass
    assert report["free_location"]["separable"] is False
