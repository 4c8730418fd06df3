# Parameter set 'wpi2018': identified from a real dVRK PSM's joint logs by psm-identify
# (see docs/identification.md). Units: mass kg; com m in the link frame; inertia kg m^2
# about the com, link-frame axes. The actuation section holds friction, rotor inertia,
# springs and offsets per joint and per wrist motor (psm_model.actuation).
# Identified for the 'simplified' variant with tool 400006: its link parameters load in every
# variant, but they reproduce the measured efforts with that one.
name: wpi2018
source: 'identified by psm-identify (consistent fit) from wpi_psm_excitation1_2018.csv; logs: a Classic PSM with
  a 400006 instrument, recorded by Wang et al. (WPI-AIM/dvrk_dynamics_identification, RA-L 2019), wpi_psm_excitation1
  of 2018; validated on its 2019 re-recording'
identification:
  model: simplified
  tool: '400006'
  gravity: [0.0, 0.0, -9.81]
  logs: [wpi_psm_excitation1_2018.csv]
  method: consistent
  solver_status: optimal
  ridge: 1.0e-06
  base_parameters: 92
  smoothing_selection:
    method: time-split validation on the training logs
    fraction: 0.6
    factors_of_default: [1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
  date: '2026-12-15'
  metric:
    train:
    - log: wpi_psm_excitation1_2018.csv
      samples: 5599
      relative: {yaw: 0.0169, pitch: 0.0972, insertion: 0.1135, roll: 0.0518, wrist_motor_1: 0.088, wrist_motor_2: 0.0842,
        wrist_motor_3: 0.0588}
      window_relative: {yaw: 0.0176, pitch: 0.1077, insertion: 0.1113, roll: 0.0559, wrist_motor_1: 0.0927, wrist_motor_2: 0.0884,
        wrist_motor_3: 0.071}
      rms: {yaw: 0.0156, pitch: 0.0649, insertion: 0.1087, roll: 0.0003, wrist_motor_1: 0.0026, wrist_motor_2: 0.002,
        wrist_motor_3: 0.0013}
    validation:
    - log: wpi_psm_excitation1_2019.csv
      samples: 5599
      relative: {yaw: 0.0195, pitch: 0.1356, insertion: 0.1025, roll: 0.2125, wrist_motor_1: 0.2263, wrist_motor_2: 0.3093,
        wrist_motor_3: 0.2707}
      window_relative: {yaw: 0.0197, pitch: 0.1583, insertion: 0.0951, roll: 0.1991, wrist_motor_1: 0.238, wrist_motor_2: 0.3118,
        wrist_motor_3: 0.2941}
      rms: {yaw: 0.018, pitch: 0.0917, insertion: 0.0971, roll: 0.0016, wrist_motor_1: 0.0074, wrist_motor_2: 0.0092,
        wrist_motor_3: 0.0075}
links:
  yaw_link:
    mass: 4.99999173
    com: [0.00271357459, 0.01528804961, 4.042499865e-20]
    inertia: {ixx: 2.542070404e-05, iyy: 2.542048176e-05, izz: 2.267097606e-08, ixy: -4.011598586e-11, ixz: 3.123745005e-22,
      iyz: -1.620368658e-22}
  pitch_link:
    mass: 7.999994547
    com: [0.002313126718, -0.01687729553, -0.02035731703]
    inertia: {ixx: 0.1356650353, iyy: 0.04025224575, izz: 0.1300642044, ixy: -0.04236906998, ixz: 0.002762502242,
      iyz: -0.007570197499}
  insertion_link:
    mass: 0.1710792114
    com: [-0.1194126415, -0.03792253213, -0.2870519796]
    inertia: {ixx: 0.01393097773, iyy: 0.01552786935, izz: 0.002005373353, ixy: -0.0006028952007, ixz: 0.004972058332,
      iyz: 0.001665854676}
  roll_link:
    mass: 0.007045500183
    com: [-0.005437036835, 0.001239444922, -0.7174087295]
    inertia: {ixx: 0.003057405903, iyy: 0.003057409987, izz: 8.99041411e-07, ixy: 4.485162606e-07, ixz: 3.711191121e-05,
      iyz: -3.694372996e-05}
  wrist_pitch_link:
    mass: 0.005593347667
    com: [-0.01184960172, 0.01623194957, 0.01969366854]
    inertia: {ixx: 1.676066806e-06, iyy: 0.0003356702236, izz: 0.0003357440399, ixy: 1.711693974e-05, ixz: -1.637895877e-05,
      iyz: 8.372124743e-07}
  wrist_yaw_link:
    mass: 0.001780601098
    com: [-0.04967204729, -0.06046556808, 0.05433785584]
    inertia: {ixx: 7.141128244e-11, iyy: 6.314167468e-11, izz: 7.094325416e-11, ixy: -3.086105082e-11, ixz: 2.804304841e-11,
      iyz: 3.432163239e-11}
  jaw_link:
    mass: 0.004211110992
    com: [0.01900643086, 0.03504313295, -0.02115162924]
    inertia: {ixx: 1.488298164e-05, iyy: 2.863107553e-06, izz: 1.20228798e-05, ixy: -1.342035782e-07, ixz: 6.547832221e-08,
      iyz: 5.865186151e-06}
actuation:
  tool: '400006'
  joints:
    yaw: {coulomb: 0.0954427383, viscous: 2.221893255e-09, offset: -0.8838749376, armature: 1.034986799e-09, dahl: 0.07391656549,
      smoothing: 0.32, dahl_shape: 20.0}
    pitch: {coulomb: 0.1965887375, viscous: 7.076999795e-11, offset: -0.08521715456, armature: 0.0, dahl: 0.1396442551,
      smoothing: 0.64, dahl_shape: 20.0}
    insertion: {coulomb: 0.3914120433, viscous: 0.4110709945, offset: 0.03815859571, armature: 0.5616590865, dahl: 0.2138682483,
      counterbalance: 0.1747756771, smoothing: 0.04, dahl_shape: 400.0}
    roll: {coulomb: 0.002154881047, viscous: 0.0004435169379, offset: -0.005028315813, armature: 0.0, spring: 0.001792364275,
      dahl: 0.001577478849, smoothing: 0.2, dahl_shape: 20.0}
    wrist_pitch: {coulomb: 8.139357461e-09, viscous: 0.001642157014, armature: 6.658140595e-06, spring: 0.002133541365,
      dahl: 0.01187512143, smoothing: 0.1, dahl_shape: 20.0}
    wrist_yaw: {coulomb: 0.0009410598351, viscous: 0.003836007679, armature: 7.641419918e-05, spring: 0.0006023789078,
      dahl: 0.002314096649, smoothing: 0.1, dahl_shape: 20.0}
    jaw: {coulomb: 0.00100772705, viscous: 0.003587586311, armature: 0.0, spring: 0.0006403898565, dahl: 0.001269185958,
      smoothing: 0.4, dahl_shape: 20.0}
  motors:
    wrist_pitch: {coulomb: 0.004958559564, viscous: 0.001557037049, offset: 0.02273493832, armature: 6.907968797e-06,
      spring: 0.002056334318, dahl: 8.548690519e-10, smoothing: 0.1}
    wrist_yaw: {coulomb: 0.004970906436, viscous: 0.001779998947, offset: -0.01493262434, armature: 0.0002581187062,
      spring: 0.005235924991, dahl: 0.00768699613, smoothing: 0.1}
    jaw: {coulomb: 0.006475093751, viscous: 0.001696809775, offset: -0.005545155682, armature: 5.213714285e-05,
      spring: 0.0001229997563, dahl: 0.009807150169, smoothing: 0.4}
