# Inertial parameter set "si-physical": the PSM Si arm's link masses from
# sawIntuitiveResearchKit share/kinematic/PSM_Si_physical.json (the Si arm's gravity
# compensation), figures as given in ../shared/reference/dvrk_psm_facts.md:
#   yaw 0.994 kg; pitch bars 1.005 / 2.060 / 2.041 kg (summed here: pitch_link 5.106 kg, which
#   the Si full model splits over its three bars as the file does); insertion 0.637 kg.
# For the controller's centres of mass as well, use si-saw.
# ESTIMATED, not from that file:
#   - every inertia: the rbe501 set's tensor of the link scaled by (this mass / rbe501 mass);
#     PSM_Si_physical.json gives no inertias;
#   - every centre of mass: the rbe501 set's (PSM_Si_physical.json has centre-of-mass offsets,
#     but their figures are not in the facts file, so none is used here);
#   - roll_link, wrist_pitch_link, wrist_yaw_link, jaw_link (the instrument, not the arm):
#     the rbe501 set's entries unchanged.
# Use with the Si arm: psm-urdf --arm si --params si-physical.
#
# Units: mass kg; com m in the link frame; inertia kg m^2 about the com, link-frame axes.
name: si-physical
source: sawIntuitiveResearchKit share/kinematic/PSM_Si_physical.json (masses of yaw_link, pitch_link, insertion_link); the rest estimated from rbe501 (see the comments)
links:
  yaw_link:  # mass from PSM_Si_physical.json; com and inertia estimated
    mass: 0.994
    com: [0.0, 0.0, 0.0]
    inertia: {ixx: 0.00048865, iyy: 0.00048865, izz: 2.982e-05, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  pitch_link:  # mass from PSM_Si_physical.json; com and inertia estimated
    mass: 5.106
    com: [0.0, 0.0, 0.0]
    inertia: {ixx: 0.140565, iyy: 0.00720967, izz: 0.14164, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  insertion_link:  # mass from PSM_Si_physical.json; com and inertia estimated
    mass: 0.637
    com: [0.0, 0.0, 0.2159]
    inertia: {ixx: 0.00030283, iyy: 0.000916324, izz: 0.000770133, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  roll_link:  # rbe501 (instrument)
    mass: 1.0
    com: [0.0, 0.0, -0.2081]
    inertia: {ixx: 0.01192, iyy: 0.01192, izz: 9.0e-06, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  wrist_pitch_link:  # rbe501 (instrument)
    mass: 1.0
    com: [-0.2081, 0.0, 0.0]
    inertia: {ixx: 2.8e-05, iyy: 8.0e-06, izz: 2.8e-05, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  wrist_yaw_link:  # rbe501 (instrument)
    mass: 1.0
    com: [0.0, -0.00455, 0.0]
    inertia: {ixx: 2.0e-06, iyy: 2.0e-06, izz: 2.0e-06, ixy: 0.0, ixz: 0.0, iyz: 0.0}
  jaw_link:  # rbe501 (instrument)
    mass: 2.0
    com: [0.0, 0.0102, 0.0]
    inertia: {ixx: 5.0e-06, iyy: 8.0e-06, izz: 9.0e-06, ixy: 0.0, ixz: 0.0, iyz: 0.0}
