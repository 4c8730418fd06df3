"""The result of an IK solve: joints, a status per sample, residuals and convergence history."""

from __future__ import annotations

from enum import IntEnum

import numpy as np

from psm_model.constants import ARM_JOINTS
from psm_model.errors import UnreachableError


class IKStatus(IntEnum):
    """Per-sample outcome of an IK solve (0 is success)."""

    OK = 0
    #: the target is within ``rcm_distance_min`` (1 mm) of the RCM.
    NEAR_RCM = 1
    #: the target needs insertion outside its limits (0 .. 0.24 m).
    INSERTION_LIMIT = 2
    #: another joint is outside its limits.
    JOINT_LIMIT = 3
    #: the iterative method did not reach its tolerance within its iteration cap.
    NOT_CONVERGED = 4


class IKResult:
    """Joint solutions for a batch of frame targets (the PSM's tool tip unless the iterative
    method was given another frame).

    Rows whose status is not ``OK`` still hold the solver's answer (the exact closed-form
    solution outside the limits, or the iterative method's last iterate); they are never
    clamped into the limits. Call :meth:`raise_for_status` to turn failures into an
    :class:`~psm_model.errors.UnreachableError`.

    Attributes:
        q: the solved joints, (N, k) [rad, m]: for the PSM's tip the arm joints (yaw, pitch,
            insertion, roll, wrist_pitch, wrist_yaw), (N, 6); see ``joint_names``.
        status: :class:`IKStatus` codes, (N,) int.
        reasons: row index -> one-line reason, for every row whose status is not OK.
        position_error: |p_target - p(q)| as the solver measured it [m], (N,) (the closed form
            computes it on first access, through the numpy FK of its geometry).
        orientation_error: rotation angle between target and achieved tip orientation [rad],
            (N,); zeros for position-only solves.
        method: ``"closed-form"`` or ``"iterative"``.
        mode: ``"pose"`` or ``"position"``.
        iterations: iterations used per sample (iterative method), else None.
        history: per sample, the error norm before each iteration and after the last
            (iterative method; the report's Fig. 8), else None.
        t: sample times [s] when the targets had them, else None.
        joint_names: the names of ``q``'s columns (prefix removed): the PSM's six arm joints
            (closed form, and the iterative method on the PSM's tip), or the joints the
            iterative method solved for on another model or frame.
        template: the iterative method's seed as a full model configuration (nq,) [rad, m]:
            the joints it did not move keep these values in :meth:`configurations`; None for
            the closed form.
        columns: the model's configuration indices of ``q``'s columns, (k,), with ``template``.
        jaw_column: with ``template``, the index of a joint named ``jaw`` that the solver did
            not move (the PSM's), else None.
    """

    def __init__(self, q, status, reasons=None, position_error=None, orientation_error=None, method="",
                 mode="pose", iterations=None, history=None, t=None, residuals=None, joint_names=None,
                 template=None, columns=None, jaw_column=None):
        self.q = q
        self.status = status
        self.reasons = {} if reasons is None else reasons
        self._position_error = position_error
        self._orientation_error = orientation_error
        self._residuals = residuals
        self.method = method
        self.mode = mode
        self.iterations = iterations
        self.history = history
        self.t = t
        self.joint_names = tuple(ARM_JOINTS) if joint_names is None else tuple(joint_names)
        self.template = template
        self.columns = columns
        self.jaw_column = jaw_column

    def _compute_residuals(self) -> None:
        if self._residuals is not None and (self._position_error is None or self._orientation_error is None):
            self._position_error, self._orientation_error = self._residuals()
            self._residuals = None

    @property
    def position_error(self) -> np.ndarray | None:
        """Position residual per sample [m], (N,)."""
        self._compute_residuals()
        return self._position_error

    @position_error.setter
    def position_error(self, value) -> None:
        self._position_error = value

    @property
    def orientation_error(self) -> np.ndarray | None:
        """Orientation residual per sample [rad], (N,)."""
        self._compute_residuals()
        return self._orientation_error

    @orientation_error.setter
    def orientation_error(self, value) -> None:
        self._orientation_error = value

    def __repr__(self) -> str:
        return (f"IKResult(method={self.method!r}, mode={self.mode!r}, samples={len(self.q)}, "
                f"failed={int(np.count_nonzero(self.status))})")

    def __len__(self) -> int:
        return len(self.q)

    @property
    def ok(self) -> bool:
        """Whether every sample succeeded."""
        return not np.any(self.status)

    @property
    def failed_rows(self) -> np.ndarray:
        """Indices (0-based) of the samples that failed."""
        return np.flatnonzero(self.status)

    def configurations(self, jaw: float = 0.0) -> np.ndarray:
        """The solutions as full model configurations (N, nq) [rad, m].

        Without a ``template`` (the closed form): the six arm joints and a constant jaw column
        ``jaw`` [rad], (N, 7) for the PSM. With one (the iterative method): the template's
        values in the joints the solver did not move, the solved columns from ``q``, and
        ``jaw`` in a held joint named ``jaw`` (the PSM's) when there is one.
        """
        if self.template is None:
            return np.column_stack([self.q, np.full(len(self.q), float(jaw))])
        out = np.tile(np.asarray(self.template, dtype=float), (len(self.q), 1))
        out[:, self.columns] = self.q
        if self.jaw_column is not None:
            out[:, self.jaw_column] = float(jaw)
        return out

    def raise_for_status(self) -> IKResult:
        """Return self when every sample succeeded.

        Raises:
            UnreachableError: listing the failed rows and their reasons.
        """
        rows = self.failed_rows
        if rows.size:
            raise UnreachableError([int(r) for r in rows], [self.reasons.get(int(r), "failed") for r in rows],
                                   total=len(self.q))
        return self
