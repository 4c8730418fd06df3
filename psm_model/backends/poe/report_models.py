"""The RBE501 report's own PSM models, typed from its tables (Jayaraju et al., WPI 2021).

Two models, as the report prints them, with its typos available as options so tests can show
what each one changes (docs/poe.md, "The report's models"):

- :func:`simplified_model`: section 3.1.2 (Table 2): the space screw axes S (6 x 7) and the
  home pose M. Kinematics only.
- :func:`ambf_model`: section 3.1.3 and 3.2: screw axes S, home pose M of the tool tip, the
  link frames M01 .. M67 (centre-of-mass frames; the products M_i = M01 ... M(i-1)i) and the
  spatial inertias G1 .. G7 = diag(I_i, m_i 1) at those frames.

Both use the report's world frame, the RCM frame, whose axes are those of this package's
``rcm_link``. Screw axes are rows ``(omega, v)`` here (the report prints them as columns).

The report's typos and differences, and the option that reproduces each one:

- the AMBF wrist-yaw screw prints ``v = (0.065, 0, 0)``; the axis passes through the wrist-yaw
  point at z = L_RCC - L_tool - L_pitch2yaw = 0.0065 m, so ``v = (0.0065, 0, 0)``
  (``wrist_yaw_typo=True`` reproduces the print);
- M67 prints the y offset ``-(L_pitch2yaw / 2) + L_yaw2CtrlPnt``; only
  ``-(L_pitch2yaw / 2 + L_yaw2CtrlPnt)`` gives the ``M7 = M`` the report claims
  (``m67_typo=True`` reproduces the print; M7 then misses M by 2 L_yaw2CtrlPnt = 20.4 mm);
- the AMBF 7th screw (the jaw) turns about the tool axis through the RCM,
  ``(0, 0, -1, 0, 0, 0)``; the official dVRK URDF and this package's turn the jaw about the
  wrist-yaw axis, as the simplified model's S7 (= S6) and Table 2's link 7 do
  (``jaw_axis="wrist_yaw"`` uses that axis);
- the G_i are in the units of the report's MATLAB model, which is scaled x10 in length: at real
  scale the rotational inertias are divided by 100 (``inertia_scale``, default 0.01); masses
  are unchanged.
- the simplified model's home M is not the dVRK tool tip: it sits on the wrist-yaw axis
  (z = 0.0065 m) with the axes of the jaw frame turned by pi about the wrist-yaw axis
  (Table 2's link-7 offset pi).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from psm_model.constants import PSM_JOINTS
from psm_model.errors import InvalidChoiceError
from psm_model.backends.poe import kinematics
from psm_model.lie import adjoint, inverse_transform, make_transform, spatial_inertia
from psm_model.backends.poe.tree import RigidBodyTree

#: The report's lengths (section 3.1.3), [m].
L_RCC = 0.4318
L_TOOL = 0.4162
L_PITCH2YAW = 0.0091
L_YAW2CTRLPNT = 0.0102

#: Joint names, in the report's order (link i moved by joint i): the PSM's.
JOINTS = PSM_JOINTS

#: Link masses m1 .. m7 (section 3.2), [kg].
MASSES = (5.0, 5.0, 2.0, 1.0, 1.0, 1.0, 2.0)

#: Diagonals of the rotational blocks of G1 .. G7 as printed (scaled-model units).
INERTIA_DIAGONALS = (
    (0.2458, 0.2458, 0.0150),
    (13.7647, 0.7060, 13.870),
    (0.09508, 0.2877, 0.2418),
    (1.1920, 1.1920, 0.0009),
    (0.0008, 0.0028, 0.0028),
    (0.0002, 0.0002, 0.0002),
    (0.0009, 0.0005, 0.0008),
)

#: Scale from the report's scaled (x10 length) inertias to real ones.
INERTIA_SCALE = 0.01

#: The screw axes common to both models (rows, angular first): yaw, pitch, insertion, roll,
#: wrist pitch.
_COMMON_SCREWS = (
    (0.0, -1.0, 0.0, 0.0, 0.0, 0.0),
    (-1.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.0, 0.0, 0.0, 0.0, 0.0, -1.0),
    (0.0, 0.0, -1.0, 0.0, 0.0, 0.0),
    (-1.0, 0.0, 0.0, 0.0, -0.0156, 0.0),
)


@dataclass(frozen=True, eq=False)
class ReportModel:
    """A model typed from the report.

    Attributes:
        name: ``"simplified"`` or ``"ambf"``.
        screws: (7, 6) space screw axes at zero joints, rows (omega, v), in the RCM frame.
        home: (4, 4) the end-effector pose M at zero joints.
        link_frames_relative: (7, 4, 4) M01 .. M67 (AMBF only, else None).
        inertias: (7, 6, 6) spatial inertias G_i at the link frames, angular first, real scale
            (AMBF only, else None).
    """

    name: str
    screws: np.ndarray
    home: np.ndarray
    link_frames_relative: np.ndarray | None = None
    inertias: np.ndarray | None = None

    @property
    def link_frames(self) -> np.ndarray:
        """(7, 4, 4) the link frames at zero joints in the RCM frame, M_i = M01 ... M(i-1)i."""
        if self.link_frames_relative is None:
            raise InvalidChoiceError("report model with link frames", self.name, ["ambf"])
        out = np.empty_like(self.link_frames_relative)
        current = np.eye(4)
        for i, relative in enumerate(self.link_frames_relative):
            current = current @ relative
            out[i] = current
        return out

    def forward_kinematics(self, q) -> np.ndarray:
        """``T(q) = exp([S_1] q_1) ... exp([S_7] q_7) M`` (eq 6): (4, 4) or (N, 4, 4)."""
        return kinematics.forward_kinematics_space(self.screws, self.home, q)

    def tree(self) -> RigidBodyTree:
        """The serial rigid-body tree of the dynamics (eq 15, 16): body i at M_i, ``A_i = Ad_{M_i^-1} S_i``."""
        frames = self.link_frames
        if self.inertias is None:
            raise InvalidChoiceError("report model with inertias", self.name, ["ambf"])
        screws = np.einsum("nij,nj->ni", adjoint(inverse_transform(frames)), self.screws)
        return RigidBodyTree(
            names=tuple(f"link{i + 1}" for i in range(7)),
            joint_names=JOINTS,
            parents=np.arange(-1, 6),
            home_in_parent=self.link_frames_relative.copy(),
            screws=screws,
            inertias=self.inertias.copy(),
        )


def simplified_model() -> ReportModel:
    """Section 3.1.2: S and M as printed (S7 repeats S6, the jaw about the wrist-yaw axis)."""
    wrist_yaw = (0.0, -1.0, 0.0, 0.0065, 0.0, 0.0)
    screws = np.array(_COMMON_SCREWS + (wrist_yaw, wrist_yaw))
    home = make_transform([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]], [0.0, 0.0, L_RCC - L_TOOL - L_PITCH2YAW])
    return ReportModel(name="simplified", screws=screws, home=home)


def ambf_link_frames_relative(m67_typo: bool = False) -> np.ndarray:
    """M01 .. M67 of section 3.2, (7, 4, 4); ``m67_typo`` uses M67's printed offset."""
    m67_y = -(L_PITCH2YAW / 2) + L_YAW2CTRLPNT if m67_typo else -(L_PITCH2YAW / 2 + L_YAW2CTRLPNT)
    return np.array([
        make_transform([[1, 0, 0], [0, 0, -1], [0, 1, 0]], [0, 0, 0]),
        make_transform([[0, 0, -1], [0, 1, 0], [1, 0, 0]], [0, 0, 0]),
        make_transform([[1, 0, 0], [0, 0, -1], [0, 1, 0]], [0, L_RCC / 2, 0]),
        make_transform(np.eye(3), [0, 0, (L_TOOL - L_RCC) / 2]),
        make_transform([[1, 0, 0], [0, 0, 1], [0, -1, 0]], [0, 0, 0]),
        make_transform([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], [0, -(L_TOOL + L_PITCH2YAW) / 2, 0]),
        make_transform([[0, 1, 0], [0, 0, -1], [-1, 0, 0]], [0, m67_y, 0]),
    ], dtype=float)


def ambf_model(wrist_yaw_typo: bool = False, m67_typo: bool = False, jaw_axis: str = "tool",
               inertia_scale: float = INERTIA_SCALE) -> ReportModel:
    """Sections 3.1.3 and 3.2: S, M, M01 .. M67, G1 .. G7.

    Args:
        wrist_yaw_typo: use the printed wrist-yaw screw ``v = (0.065, 0, 0)`` instead of 0.0065.
        m67_typo: use M67's printed offset ``-(L_pitch2yaw/2) + L_yaw2CtrlPnt``.
        jaw_axis: ``"tool"`` (the report's S7, about the tool axis) or ``"wrist_yaw"`` (the jaw
            about the wrist-yaw axis, as in the URDF).
        inertia_scale: factor on the printed rotational inertias (0.01: real scale; 1: as printed).
    """
    choices = ("tool", "wrist_yaw")
    if jaw_axis not in choices:
        raise InvalidChoiceError("jaw axis", jaw_axis, choices)
    wrist_yaw = (0.0, -1.0, 0.0, 0.065 if wrist_yaw_typo else 0.0065, 0.0, 0.0)
    jaw = (0.0, 0.0, -1.0, 0.0, 0.0, 0.0) if jaw_axis == "tool" else (0.0, -1.0, 0.0, 0.0065, 0.0, 0.0)
    screws = np.array(_COMMON_SCREWS + (wrist_yaw, jaw))
    home = make_transform([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]],
                 [0.0, 0.0, L_RCC - L_TOOL - L_PITCH2YAW - L_YAW2CTRLPNT])
    inertias = np.array([spatial_inertia(m, np.zeros(3), inertia_scale * np.diag(d))
                         for m, d in zip(MASSES, INERTIA_DIAGONALS)])
    return ReportModel(name="ambf", screws=screws, home=home,
                       link_frames_relative=ambf_link_frames_relative(m67_typo), inertias=inertias)
