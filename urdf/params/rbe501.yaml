# Inertial parameter set "rbe501": the RBE501 course report, section 3.2 (masses m1..m7,
# rotational inertias G1..G7 about the link centres of mass, centre-of-mass frames M01..M67).
#
# Conversion to this file (checked by tests/description/test_params.py):
# - The report's MATLAB model is scaled x10 in length and G1..G7 are in those units; at real
#   scale an inertia of the same mass scales by 1/10^2, so every G entry is divided by 100.
# - The centre-of-mass frames M_i = M01 M12 ... M(i-1)i (at zero joints, in rcm_link) are
#   expressed in this model's link frames (the dVRK DH frames) at zero joints: com is the
#   position of M_i in the link frame, and the inertia is R G_i R^T with R the rotation of M_i
#   in the link frame (a signed permutation, so the tensors stay diagonal).
# - The report's M67 prints -(L_pitch2yaw/2) + L_yaw2CtrlPnt; its product then misses the
#   M7 = M it claims by 20.4 mm. -(L_pitch2yaw/2 + L_yaw2CtrlPnt) gives M7 = M, and is used.
# - Link 7 (the jaw) is one body turning about the wrist-yaw axis with the `jaw` joint.
# - In the full model, pitch_link's mass and inertia are split over the parallelogram bodies
#   (see docs/model.md); the other links are the same in both variants.
#
# Units: mass kg; com m in the link frame; inertia kg m^2 about the com, link-frame axes.
name: rbe501
source: RBE501 report (Jayaraju, Mehrotra, Pandey, Zhou, WPI 2021), section 3.2
links:
  yaw_link:
    mass: 5.0
    com: [0.0, 0.0, 0.0]
    inertia: {ixx: 0.002458, iyy: 0.002458, izz: 0.00015, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  pitch_link:
    mass: 5.0
    com: [0.0, 0.0, 0.0]
    inertia: {ixx: 0.137647, iyy: 0.00706, izz: 0.1387, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  insertion_link:
    mass: 2.0
    com: [0.0, 0.0, 0.2159]
    inertia: {ixx: 0.0009508, iyy: 0.002877, izz: 0.002418, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  roll_link:
    mass: 1.0
    com: [0.0, 0.0, -0.2081]
    inertia: {ixx: 0.01192, iyy: 0.01192, izz: 0.000009, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  wrist_pitch_link:
    mass: 1.0
    com: [-0.2081, 0.0, 0.0]
    inertia: {ixx: 0.000028, iyy: 0.000008, izz: 0.000028, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  wrist_yaw_link:
    mass: 1.0
    com: [0.0, -0.00455, 0.0]
    inertia: {ixx: 0.000002, iyy: 0.000002, izz: 0.000002, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  jaw_link:
    mass: 2.0
    com: [0.0, 0.0102, 0.0]
    inertia: {ixx: 0.000005, iyy: 0.000008, izz: 0.000009, ixy: 0.0, ixz: 0.0, iyz: 0.0}
