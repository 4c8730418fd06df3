"""Excitation design (psm_model.identification.excite, ``psm-identify excite``).

The checks do not trust the optimiser: the Fourier series is re-evaluated densely from its
coefficients with the formulas written here from the spec, against bounds rebuilt here from the
model's limits and the dVRK's numbers; the conditioning is compared with Wang et al.'s 2018
excitation through Pinocchio's own regressor plus Coulomb and viscous columns, built here; the
synthetic recovery simulates the efforts through ``rnea`` and the actuation model, not the
regressor.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
import scipy.linalg
import scipy.signal
from helpers import assert_close

from identification.synthetic_arm import DAHL_SHAPE, SMOOTHING, excitation, make_arm, true_efforts
from psm_model import load_model
from psm_model.cli.identify import main
from psm_model.constants import PSM_JOINTS
from psm_model.identification import ProcessedLog, identify, read_log
from psm_model.identification.excite import (
    OBJECTIVE_SAMPLES,
    Objective,
    coefficient_scales,
    conditioning,
    design_excitation,
    sample,
    start_point,
)
from psm_model.identification.fit import parameter_scales, prior_parameters
from psm_model.io import read_table

#: ``<repo>/../shared/reference`` as in tests/conftest.py (and, for a git worktree kept one
#: folder deeper, ``<repo>/../../shared/reference``).
_REPO = Path(__file__).resolve().parents[2]
SHARED_REFERENCE = next((p for p in (_REPO.parent / "shared" / "reference", _REPO.parent.parent / "shared" / "reference")
                         if p.is_dir()), _REPO.parent / "shared" / "reference")
WANG_2018 = SHARED_REFERENCE / "dvrk_logs" / "wpi_psm_excitation1_2018.csv"

#: The dVRK's joint-trajectory maxima (sawIntuitiveResearchKit mtsIntuitiveResearchKitPSM.cpp),
#: written out here: 180 deg/s, 0.2 m/s, 3 x 360 deg/s; 180 deg/s^2, 0.2 m/s^2, 2 x 360 deg/s^2.
VELOCITY = np.radians([180, 180, 0, 1080, 1080, 1080, 1080]) + np.array([0, 0, 0.2, 0, 0, 0, 0])
ACCELERATION = np.radians([180, 180, 0, 720, 720, 720, 720]) + np.array([0, 0, 0.2, 0, 0, 0, 0])
MIN_INSERTION = 0.05
#: A short design (several seconds): 5 harmonics, 6 iterations.
DESIGN = {"harmonics": 5, "base_frequency": 0.1, "min_insertion": MIN_INSERTION, "seed": 1, "iterations": 6}


@pytest.fixture(scope="module")
def designed():
    return design_excitation(**DESIGN)


def _series(trajectory, t):
    """q, v, a of the Fourier series from its coefficients (the module docstring's formulas)."""
    f, q0, a, b = trajectory.base_frequency, trajectory.offset, trajectory.a, trajectory.b
    q = np.tile(q0, (len(t), 1))
    v = np.zeros_like(q)
    acc = np.zeros_like(q)
    for k in range(a.shape[1]):
        w = 2 * math.pi * f * (k + 1)
        s, c = np.sin(w * t)[:, None], np.cos(w * t)[:, None]
        q += a[:, k] / w * s - b[:, k] / w * c
        v += a[:, k] * c + b[:, k] * s
        acc += -a[:, k] * w * s + b[:, k] * w * c
    return q, v, acc


def _window(psm):
    """The position window: 10 % of each range kept at both ends, insertion >= 0.05 m, jaw >= 0."""
    low, high = psm.lower_limits.copy(), psm.upper_limits.copy()
    margin = 0.1 * (high - low)
    lower, upper = low + margin, high - margin
    lower[2] = max(lower[2], MIN_INSERTION)
    lower[6] = max(low[6], 0.0) + margin[6]
    return lower, upper


def test_limits_hold_on_a_dense_resampling(designed):
    psm = load_model("simplified", tool="400006")
    lower, upper = _window(psm)
    trajectory = designed.trajectory
    t = np.linspace(0, trajectory.period, 50001)  # 10000 points per cycle of the 5th harmonic
    q, v, a = _series(trajectory, t)
    assert np.all(q >= lower - 1e-12) and np.all(q <= upper + 1e-12), (q.min(axis=0), lower, q.max(axis=0), upper)
    assert np.all(np.abs(v) <= VELOCITY + 1e-12), np.abs(v).max(axis=0)
    assert np.all(np.abs(a) <= ACCELERATION + 1e-12), np.abs(a).max(axis=0)
    assert np.all(q[:, 2] >= MIN_INSERTION)
    # at rest at both ends of the period, and the same pose there
    assert_close(v[[0, -1]], 0.0, atol=1e-12, what="rest velocity")
    assert_close(a[[0, -1]], 0.0, atol=1e-12, what="rest acceleration")
    assert_close(q[-1], q[0], atol=1e-12, what="periodic pose")
    # it moves: every joint uses a good part of its window or of its rate bound
    travel = (q.max(axis=0) - q.min(axis=0)) / (upper - lower)
    assert np.all(travel > 0.05), travel
    # the module's own evaluation is the same series; its rates are the derivatives of its positions
    q_m, v_m, a_m = trajectory.evaluate(t)
    assert_close(q_m, q, atol=1e-12, what="q")
    assert_close(v_m, v, atol=1e-12, what="v")
    assert_close(a_m, a, atol=1e-11, what="a")
    dt = t[1] - t[0]
    assert_close(np.gradient(q, dt, axis=0)[1:-1], v[1:-1], atol=1e-6, what="dq/dt")


def test_the_design_is_deterministic_for_a_seed(designed):
    again = design_excitation(**{**DESIGN, "iterations": 1})
    first = design_excitation(**{**DESIGN, "iterations": 1})
    assert_close(again.trajectory.vector(), first.trajectory.vector(), atol=1e-12, what="same seed")
    other = design_excitation(**{**DESIGN, "iterations": 1, "seed": 4})
    assert np.max(np.abs(other.trajectory.vector() - first.trajectory.vector())) > 1e-3
    # the design is the best iterate, better than the start; the objective is the sum of the two
    # log condition numbers the conditioning reports
    end, start = designed.conditioning, designed.start
    assert_close(math.log(end.condition) + math.log(end.classical), min(designed.history), atol=1e-6,
                 what="best iterate")
    assert_close(math.log(start.condition) + math.log(start.classical), designed.history[0], atol=1e-6, what="start")
    assert min(designed.history) < designed.history[0]


def test_the_batched_objective_is_each_trajectory_alone(designed):
    """The optimiser evaluates many trajectories in one regressor call (separator samples between
    them for the Dahl state): each value equals that trajectory's conditioning computed alone, and
    the gradient is the derivative (central differences, 1e-5)."""
    regressor, base = designed.regressor, designed.base
    bounds = designed.bounds
    scale = coefficient_scales(bounds, 0.1, 5)
    t = (np.arange(OBJECTIVE_SAMPLES) + 0.5) / (OBJECTIVE_SAMPLES * 0.1)
    objective = Objective(regressor, base, t, 0.1, scale)
    rng = np.random.default_rng(8)
    trajectories = [start_point(bounds, 0.1, 5, rng) for _ in range(3)]
    batched = objective.log_conditions(np.array([x.vector() / scale for x in trajectories]))
    for value, trajectory in zip(batched, trajectories):
        alone = conditioning(regressor, base, *trajectory.evaluate(t), t)
        assert_close(value, math.log(alone.condition) + math.log(alone.classical), atol=1e-9, what="batched")
    z = trajectories[0].vector() / scale
    gradient = objective.gradient(z)
    for i in (0, 3, 40, 75):
        e = np.zeros_like(z)
        e[i] = 1e-5
        central = (objective.value(z + e) - objective.value(z - e)) / 2e-5
        assert_close(gradient[i], central, atol=1e-3 * max(1.0, abs(central)), what=f"d objective / d z[{i}]")


def _pinocchio_regressor(psm, q, v, a):
    """Pinocchio's joint torque regressor of the serial model plus Coulomb (sign) and viscous
    columns per joint, stacked: (7 N, 70 + 14)."""
    model = psm.model
    model.gravity = pin.Motion(np.asarray(psm.gravity, dtype=float), np.zeros(3))
    data = model.createData()
    rows = []
    for k in range(len(q)):
        rigid = pin.computeJointTorqueRegressor(model, data, q[k], v[k], a[k])
        rows.append(np.hstack([rigid, np.diag(np.sign(v[k])), np.diag(v[k])]))
    return np.vstack(rows)


def _condition(W, columns):
    W = W[:, columns]
    s = np.linalg.svd(W / np.linalg.norm(W, axis=0), compute_uv=False)
    return s[0] / s[-1], int(np.sum(s > 1e-9 * s[0]))


def test_conditioning_beats_wang_2018_through_pinocchios_regressor(designed):
    if not WANG_2018.is_file():
        pytest.skip(f"the dVRK logs are not available: {WANG_2018.parent} (needs ../shared/reference beside the repo)")
    psm = load_model("simplified", tool="400006")
    rng = np.random.default_rng(11)
    generic = _pinocchio_regressor(psm, psm.random_configuration(rng, 200), rng.normal(size=(200, 7)),
                                   rng.normal(size=(200, 7)))
    norms = np.linalg.norm(generic, axis=0)
    used = np.flatnonzero(norms > 1e-12 * norms.max())
    R, perm = scipy.linalg.qr(generic[:, used] / norms[used], mode="r", pivoting=True)
    diagonal = np.abs(np.diag(R))
    rank = int(np.sum(diagonal > 1e-9 * diagonal[0]))
    columns = used[perm[:rank]]
    # the log: rates by a Savitzky-Golay fit (cubic, 0.105 s), every 4th sample, the edges dropped
    log = read_log(WANG_2018)
    dt = float(np.median(np.diff(log.t)))
    smooth = [scipy.signal.savgol_filter(log.q, 21, 3, deriv=d, delta=dt, axis=0) for d in range(3)]
    keep = slice(20, len(log.t) - 20, 4)
    wang, wang_rank = _condition(_pinocchio_regressor(psm, *(x[keep] for x in smooth)), columns)
    t, q, v, a = sample(designed.trajectory, designed.trajectory.period, 50.0)
    ours, our_rank = _condition(_pinocchio_regressor(psm, q, v, a), columns)
    assert our_rank == wang_rank == rank
    assert ours <= wang, (ours, wang)


def _run(argv, capsys):
    code = main(argv)
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def test_command_writes_the_csv_report_and_plot(tmp_path, capsys):
    out, report, plot = tmp_path / "e.csv", tmp_path / "e.json", tmp_path / "e.png"
    argv = ["excite", "-o", str(out), "--duration", "10", "--harmonics", "3", "--iterations", "2", "--rate", "100",
            "--report", str(report), "--plot", str(plot)]
    compare = WANG_2018.is_file()
    code, text, err = _run(argv + (["--compare", str(WANG_2018)] if compare else []), capsys)
    assert code == 0, err
    table = read_table(out, ["t", *PSM_JOINTS, *(f"{j}_vel" for j in PSM_JOINTS), *(f"{j}_acc" for j in PSM_JOINTS)])
    t = table.columns["t"]
    assert_close(t, np.arange(1001) / 100.0, atol=1e-12, what="t")
    q = table.stack(PSM_JOINTS)
    v = table.stack([f"{j}_vel" for j in PSM_JOINTS])
    a = table.stack([f"{j}_acc" for j in PSM_JOINTS])
    # the columns are one trajectory: central differences of q and v against v and a
    assert_close(np.gradient(q, 0.01, axis=0)[2:-2], v[2:-2], atol=2e-3, what="dq/dt")
    assert_close(np.gradient(v, 0.01, axis=0)[2:-2], a[2:-2], atol=2e-2, what="dv/dt")
    lower, upper = _window(load_model("simplified", tool="400006"))
    assert np.all(q >= lower) and np.all(q <= upper)
    assert_close(v[[0, -1]], 0.0, atol=1e-12, what="at rest")
    figures = json.loads(report.read_text())
    assert figures["designed"]["rank"] == figures["designed"]["base_parameters"]
    assert figures["designed"]["samples"] == len(t)
    assert_close(figures["trajectory"]["rest_pose"], q[0], atol=1e-15, what="rest pose")
    assert plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "excitation: condition number" in text
    if compare:
        wang = figures["compared"][0]
        assert wang["rank"] == wang["base_parameters"] and wang["samples"] > 5000
        # the log's insertion peak rate exceeds the dVRK's 0.2 m/s trajectory maximum
        assert wang["margins"]["insertion"]["velocity_fraction"] > 1.0


@pytest.mark.parametrize("options, message", [
    (["--duration", "25"], "whole number of periods"),
    (["--harmonics", "0"], "--harmonics"),
    (["--rate", "1"], "half the rate"),
    (["--base-frequency", "nan"], "not finite"),
    (["--min-insertion", "-0.01"], "must lie in [0, 0.3] m"),
    (["--min-insertion", "0.3"], "leaves no room"),
    (["--seed", "x"], "not an integer"),
    (["--tool", "nope"], "unknown tool"),
    (["--compare", "missing.csv"], "missing.csv"),
])
def test_bad_options_give_one_line_and_no_file(tmp_path, capsys, monkeypatch, options, message):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "e.csv"
    try:
        code, _, err = _run(["excite", "-o", str(out), *options], capsys)
    except SystemExit as exc:  # argparse's usage errors
        code, err = exc.code, capsys.readouterr().err
    assert code == 2
    assert len(err.strip().splitlines()) == 1 and message in err, err
    assert not out.exists()


def test_a_bad_compare_log_names_its_file_and_line(tmp_path, capsys):
    log = tmp_path / "log.csv"
    log.write_text("t,yaw\n0,1\n")
    out = tmp_path / "e.csv"
    code, _, err = _run(["excite", "-o", str(out), "--compare", str(log)], capsys)
    assert code == 2 and "log.csv" in err and len(err.strip().splitlines()) == 1, err
    assert not out.exists()


def test_a_fit_on_the_designed_trajectory_recovers_the_base_parameters(designed, tmp_path):
    """Efforts of a known arm along the design (rnea + its actuation model), fitted. Noise-free:
    every base parameter within 1 % of its physical scale (the base map's row applied to the
    fit's parameter scales: link masses, mass x length, mass x length^2, rms efforts). With 1 %
    noise: another trajectory predicted as well as the known set predicts it."""
    psm, truth = make_arm(tmp_path)
    t, q, v, a = sample(designed.trajectory, 2 * designed.trajectory.period, 50.0)
    efforts = true_efforts(psm, truth, t, q, v, a)
    fit = identify([ProcessedLog(t, q, v, a, efforts, "designed")], model="simplified", consistent=False,
                   smoothing=SMOOTHING, dahl_shape=DAHL_SHAPE)
    theta = np.concatenate([prior_parameters(), truth.vector])
    scale = np.abs(fit.base.matrix) @ parameter_scales(truth, np.sqrt(np.mean(efforts**2, axis=0)))
    assert_close(fit.wls.beta / scale, fit.base.of(theta) / scale, atol=1e-2, what="base parameters / scale")
    rng = np.random.default_rng(2)
    rms = np.sqrt(np.mean(efforts**2, axis=0))
    noisy = efforts + 0.01 * rms * rng.normal(size=efforts.shape)
    fit = identify([ProcessedLog(t, q, v, a, noisy, "noisy")], model="simplified", consistent=False,
                   smoothing=SMOOTHING, dahl_shape=DAHL_SHAPE)
    t2 = np.arange(0, 8.0, 1 / 50.0)
    q2, v2, a2 = excitation(psm, t2, np.random.default_rng(5))  # another family of trajectories
    exact = true_efforts(psm, truth, t2, q2, v2, a2)
    measured = exact + 0.01 * rms * rng.normal(size=exact.shape)
    other = ProcessedLog(t2, q2, v2, a2, measured, "other")
    fitted_error = np.sqrt(np.mean((fit.predict(other) - measured) ** 2, axis=0))
    true_error = np.sqrt(np.mean((exact - measured) ** 2, axis=0))
    assert np.all(fitted_error <= 1.1 * true_error), fitted_error / true_error
