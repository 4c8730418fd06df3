# Inertial parameter set "si-saw": the dVRK controller's gravity model of the PSM Si,
# sawIntuitiveResearchKit share/kinematic/PSM_Si_physical.json, carried onto psm-model's PSM Si
# FULL model (model:=full arm:=si, tool 400006): its yaw, pitch and insertion gravity efforts
# are the controller's at any mounting pitch, to 2e-5 N m / N (the file's rounded angles tilt
# its insertion axis by 3e-6 rad off psm-model's exactly closed chain; docs/controller.md).
# Derived by scripts/derive_si_saw.py PATH/TO/PSM_Si_physical.json (its docstring says how).
#
# FROM THE FILE (its figures: yaw 0.994 kg, bars 1.005 / 2.060 / 2.041 kg, insertion 0.637 kg,
# and each row's centre of mass):
#   - yaw_link: row 1's mass; its centre of mass is row 1's (-0.094, 0.082, 0) plus the part of the
#     bars' first moment that stays fixed in yaw_link (the second bar translates) and that the
#     bars' one shared centre of mass cannot carry;
#   - pitch_link: rows 3-5 summed; the full model's three bars carry 1.005 / 2.060 / 2.041 of
#     5.106 each (psm_dimensions.xacro); the centre of mass (pitch frame, at the RCM) is the one
#     that reproduces the three bars' first moment turning with pitch;
#   - insertion_link: row 7's body (0.637 kg at (0.018, 0, 0.060) in row 7's frame), less the
#     instrument's four nominal links (4 g), with the centre of mass that keeps their first
#     moment at zero instrument joints (for tool 400006; another tool's roll row moves the
#     instrument's 4 g, a difference of at most 4e-3 kg * 9.81 m/s^2 * 0.06 m = 2.4e-3 N m).
# ASSUMED (the file has no more):
#   - every rotational inertia: the rbe501 set's tensor of the link scaled by (this mass / rbe501
#     mass); PSM_Si_physical.json gives none, and gravity does not use them;
#   - roll_link, wrist_pitch_link, wrist_yaw_link, jaw_link (the instrument, which the controller
#     does not model): 1 g each, centred on the link origin, a 1 mm sphere's inertia.
# With the simplified model or the Classic arm the set gives other efforts than the controller's
# (the bars' split is the Si full model's).
#
# Units: mass kg; com m in the link frame; inertia kg m^2 about the com, link-frame axes.
name: si-saw
source: sawIntuitiveResearchKit share/kinematic/PSM_Si_physical.json (masses and first moments, for the PSM Si full model); inertias and the instrument assumed (see the comments)
links:
  yaw_link:
    mass: 0.994
    com: [0.0018953993147446618, 0.08199998989790455, 0.0]
    inertia: {ixx: 0.0004886504, iyy: 0.0004886504, izz: 2.982e-5, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  pitch_link:
    mass: 5.106
    com: [0.1789167163167003, 0.08392495539440434, 0.0]
    inertia: {ixx: 0.14056511639999997, iyy: 0.0072096719999999994, izz: 0.14164043999999998, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  insertion_link:
    mass: 0.633
    com: [0.01811451848174976, -5.0657179560908343e-8, 0.05781988517590355]
    inertia: {ixx: 0.0003009282, iyy: 0.0009105704999999999, izz: 0.000765297, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  roll_link:  # assumed (instrument)
    mass: 0.001
    com: [0.0, 0.0, 0.0]
    inertia: {ixx: 4.0e-10, iyy: 4.0e-10, izz: 4.0e-10, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  wrist_pitch_link:  # assumed (instrument)
    mass: 0.001
    com: [0.0, 0.0, 0.0]
    inertia: {ixx: 4.0e-10, iyy: 4.0e-10, izz: 4.0e-10, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  wrist_yaw_link:  # assumed (instrument)
    mass: 0.001
    com: [0.0, 0.0, 0.0]
    inertia: {ixx: 4.0e-10, iyy: 4.0e-10, izz: 4.0e-10, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  jaw_link:  # assumed (instrument)
    mass: 0.001
    com: [0.0, 0.0, 0.0]
    inertia: {ixx: 4.0e-10, iyy: 4.0e-10, izz: 4.0e-10, ixy: 0.0, ixz: 0.0, iyz: 0.0}
