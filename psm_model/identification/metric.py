"""The identification metric, implemented once: how well a model predicts a log's efforts.

Preprocessing (:func:`preprocess`): the measured efforts and the joint positions are filtered
by a zero-phase 4th-order Butterworth low-pass at 4 Hz (``scipy.signal.butter`` +
``filtfilt``), the rates are central differences of the filtered positions (velocity, then
acceleration from the velocity; ``numpy.gradient``), and 200 samples are dropped at each end.

Comparison (:func:`evaluate`): per joint, the relative error ``||tau_f - tau_pred|| /
||tau_f||`` and the rms error [N m; N for insertion], with the wrist (wrist_pitch, wrist_yaw,
jaw) compared in motor space, ``tau_motor = A^T tau_joint`` (A the wrist block of the
instrument's actuator-to-joint coupling), over the whole processed log and over its first
1,111 samples (the window of Wang et al., RA-L 2019).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, filtfilt

from psm_model.actuation import WRIST_JOINTS, wrist_coupling
from psm_model.constants import PSM_JOINTS
from psm_model.errors import InvalidValueError
from psm_model.identification.logs import JointLog, check_log

#: Low-pass cut-off [Hz], filter order and samples dropped at each end.
CUTOFF_HZ = 4.0
FILTER_ORDER = 4
DROP_SAMPLES = 200
#: Wang et al.'s comparison window: the first samples after the cut.
WANG_WINDOW = 1111

#: Metric rows: the arm joints in joint space, then the three wrist motors.
METRIC_ROWS: tuple[str, ...] = ("yaw", "pitch", "insertion", "roll", "wrist_motor_1", "wrist_motor_2", "wrist_motor_3")

#: The column of Wang et al.'s figures in the tables.
REFERENCE_COLUMN = "Wang et al. (RA-L 2019)"
#: Wang et al. (RA-L 2019), relative errors on their held-out excitation, in the window.
WANG_2019: dict[str, float] = {
    "yaw": 0.093, "pitch": 0.178, "insertion": 0.191, "roll": 0.135,
    "wrist_motor_1": 0.239, "wrist_motor_2": 0.213, "wrist_motor_3": 0.264,
}


@dataclass
class ProcessedLog:
    """A log after the metric's preprocessing.

    Attributes:
        t: times [s], (N,).
        q: filtered positions [rad; m], (N, 7).
        velocity: central differences of q, (N, 7).
        acceleration: central differences of the velocity, (N, 7).
        effort: filtered measured efforts [N m; N], (N, 7).
        name: where it came from.
        pipeline: the name of the preprocessing (:mod:`psm_model.identification.pipelines`).
    """

    t: np.ndarray
    q: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    effort: np.ndarray
    name: str = "<memory>"
    pipeline: str = "4hz"

    def __len__(self) -> int:
        return len(self.t)

    def joints_csv(self) -> str:
        """The processed positions and rates as a joints CSV (``t``, the joints, ``_vel``, ``_acc``),
        the input format of ``psm-id``."""
        from psm_model.io import format_rows

        header = ["t", *PSM_JOINTS] + [f"{j}_vel" for j in PSM_JOINTS] + [f"{j}_acc" for j in PSM_JOINTS]
        return format_rows(header, np.column_stack([self.t, self.q, self.velocity, self.acceleration]))

    def select(self, index) -> ProcessedLog:
        """The samples ``index`` (a slice, mask or index array)."""
        return ProcessedLog(self.t[index], self.q[index], self.velocity[index], self.acceleration[index],
                            self.effort[index], self.name, self.pipeline)


def lowpass(values: np.ndarray, sample_rate: float, cutoff: float = CUTOFF_HZ, order: int = FILTER_ORDER) -> np.ndarray:
    """Zero-phase Butterworth low-pass along axis 0."""
    if not 0 < cutoff < sample_rate / 2:
        raise InvalidValueError(f"cut-off {cutoff} Hz must lie in (0, {sample_rate / 2:g}) Hz at {sample_rate:g} Hz")
    b, a = butter(order, cutoff, btype="low", fs=sample_rate)
    return filtfilt(b, a, values, axis=0)


def preprocess(log: JointLog, cutoff: float = CUTOFF_HZ, drop: int = DROP_SAMPLES) -> ProcessedLog:
    """The metric's preprocessing of a log (see the module docstring)."""
    check_log(log)
    fs = log.sample_rate
    dt = 1.0 / fs
    q = lowpass(np.asarray(log.q, dtype=float), fs, cutoff)
    effort = lowpass(np.asarray(log.effort, dtype=float), fs, cutoff)
    velocity = np.gradient(q, dt, axis=0)
    acceleration = np.gradient(velocity, dt, axis=0)
    keep = slice(drop, len(log.t) - drop)
    return ProcessedLog(np.asarray(log.t, dtype=float)[keep], q[keep], velocity[keep], acceleration[keep],
                        effort[keep], log.name)


def to_metric_space(tau: np.ndarray, coupling: np.ndarray | None = None, joint_names=PSM_JOINTS) -> np.ndarray:
    """Joint efforts (N, 7) -> metric rows (N, 7): arm joints as they are, wrist as ``A^T tau``."""
    A = wrist_coupling() if coupling is None else np.asarray(coupling)
    tau = np.asarray(tau, dtype=float)
    wrist = [list(joint_names).index(j) for j in WRIST_JOINTS]
    arm = [i for i in range(len(joint_names)) if i not in wrist]
    return np.concatenate([tau[..., arm], tau[..., wrist] @ A], axis=-1)


def metric_matrix(coupling: np.ndarray | None = None, joint_names=PSM_JOINTS) -> np.ndarray:
    """P with ``to_metric_space(tau) = tau @ P.T`` (7 x 7)."""
    return to_metric_space(np.eye(len(joint_names)), coupling, joint_names).T


@dataclass
class MetricTable:
    """Relative and rms errors per metric row.

    Attributes:
        rows: :data:`METRIC_ROWS`.
        relative: ||tau_f - tau_pred|| / ||tau_f|| over the processed log, (7,).
        rms: rms error [N m; N], (7,).
        window_relative: the relative error over the first :data:`WANG_WINDOW` samples, (7,).
        window_rms: the rms error there, (7,).
        samples: processed samples compared.
        name: the log's name.
        metric: the signal pipeline's name (:mod:`psm_model.identification.pipelines`).
    """

    rows: tuple[str, ...]
    relative: np.ndarray
    rms: np.ndarray
    window_relative: np.ndarray
    window_rms: np.ndarray
    samples: int
    name: str = ""
    metric: str = "4hz"

    def to_dict(self) -> dict:
        """Plain floats, JSON-ready."""
        return {"log": self.name, "samples": self.samples, "metric": self.metric,
                "relative": dict(zip(self.rows, map(float, self.relative))),
                "rms": dict(zip(self.rows, map(float, self.rms))),
                "window_relative": dict(zip(self.rows, map(float, self.window_relative))),
                "window_rms": dict(zip(self.rows, map(float, self.window_rms)))}

    def format(self, reference: dict[str, float] | None = WANG_2019) -> str:
        """A text table, one metric row per line, units in the headers, with Wang et al.'s
        figures beside and a last verdict line (which rows beat them in the window)."""
        head = (f"{'row':<14}{'relative [-]':>14}{'rms [N m; N]':>14}{'window rel. [-]':>17}"
                f"{'window rms [N m; N]':>21}")
        if reference:
            head += f"{REFERENCE_COLUMN:>26}"
        lines = [f"{self.name} ({self.metric} metric): {self.samples} samples after the cut "
                 f"(window: first {min(WANG_WINDOW, self.samples)})", head]
        for i, row in enumerate(self.rows):
            line = (f"{row:<14}{self.relative[i]:>14.4f}{self.rms[i]:>14.4g}{self.window_relative[i]:>17.4f}"
                    f"{self.window_rms[i]:>21.4g}")
            if reference:
                ref = reference.get(row)
                line += f"{ref:>26.3f}" if ref is not None else f"{'-':>26}"
            lines.append(line)
        if reference:
            lines.append(self.verdict(reference))
        return "\n".join(lines)

    def verdict(self, reference: dict[str, float] = WANG_2019) -> str:
        """One line: on how many rows the window's relative error is below ``reference``."""
        rows = [r for r in self.rows if r in reference]
        behind = [r for r in rows if not self.window_relative[self.rows.index(r)] < reference[r]]
        if not behind:
            return f"verdict: better than {REFERENCE_COLUMN} on all {len(rows)} rows (window, {self.metric} metric)"
        return (f"verdict: better than {REFERENCE_COLUMN} on {len(rows) - len(behind)} of {len(rows)} rows "
                f"(window, {self.metric} metric); behind on {', '.join(behind)}")


def _errors(measured: np.ndarray, predicted: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    diff = measured - predicted
    norm = np.linalg.norm(measured, axis=0)
    relative = np.linalg.norm(diff, axis=0) / np.where(norm > 0, norm, np.nan)
    return relative, np.sqrt(np.mean(diff**2, axis=0))


def evaluate(measured: np.ndarray, predicted: np.ndarray, coupling: np.ndarray | None = None,
             name: str = "", window: int = WANG_WINDOW, metric: str = "4hz") -> MetricTable:
    """Compare predicted joint efforts with (filtered) measured ones, both (N, 7) in joint space
    (``metric``: the name of the pipeline that processed them, for the table)."""
    measured = to_metric_space(measured, coupling)
    predicted = to_metric_space(predicted, coupling)
    relative, rms = _errors(measured, predicted)
    w_rel, w_rms = _errors(measured[:window], predicted[:window])
    return MetricTable(METRIC_ROWS, relative, rms, w_rel, w_rms, len(measured), name, metric)
