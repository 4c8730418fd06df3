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
  base_parameters: 80
  smoothing_selection:
    method: time-split validation on the training logs
    fraction: 0.6
    factors_of_default: [1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
  date: '2026-12-15'
  metric:
    train:
    - log: wpi_psm_excitation1_2018.csv
      samples: 5599
      relative: {yaw: 0.0225, pitch: 0.1217, insertion: 0.1279, roll: 0.0873, wrist_motor_1: 0.1859, wrist_motor_2: 0.146,
        wrist_motor_3: 0.1777}
      window_relative: {yaw: 0.0232, pitch: 0.1371, insertion: 0.1271, roll: 0.103, wrist_motor_1: 0.2, wrist_motor_2: 0.1586,
        wrist_motor_3: 0.2066}
      rms: {yaw: 0.0208, pitch: 0.0812, insertion: 0.1225, roll: 0.0005, wrist_motor_1: 0.0054, wrist_motor_2: 0.0035,
        wrist_motor_3: 0.004}
    validation:
    - log: wpi_psm_excitation1_2019.csv
      samples: 5599
      relative: {yaw: 0.0237, pitch: 0.1472, insertion: 0.115, roll: 0.2296, wrist_motor_1: 0.3045, wrist_motor_2: 0.3551,
        wrist_motor_3: 0.3474}
      window_relative: {yaw: 0.0235, pitch: 0.1712, insertion: 0.109, roll: 0.2188, wrist_motor_1: 0.3236, wrist_motor_2: 0.3731,
        wrist_motor_3: 0.3869}
      rms: {yaw: 0.0219, pitch: 0.0995, insertion: 0.109, roll: 0.0017, wrist_motor_1: 0.0099, wrist_motor_2: 0.0106,
        wrist_motor_3: 0.0097}
links:
  yaw_link:
    mass: 4.999998814
    com: [0.003475642296, 0.01912359252, -2.80402615e-19]
    inertia: {ixx: 1.337762791e-06, iyy: 1.337411474e-06, izz: 2.090591449e-08, ixy: -6.605010739e-11, ixz: -9.709220244e-24,
      iyz: 2.043072562e-23}
  pitch_link:
    mass: 7.999999115
    com: [0.001860179248, -0.01696638132, -0.02569976261]
    inertia: {ixx: 0.1261932896, iyy: 0.03609328349, izz: 0.1210451809, ixy: -0.03948403366, ixz: 0.001421399131,
      iyz: -0.006304573922}
  insertion_link:
    mass: 0.1586216636
    com: [-0.1072334427, 0.005631363416, -0.296834495]
    inertia: {ixx: 0.01397846706, iyy: 0.01599290347, izz: 0.002031971551, ixy: -0.0001296878402, ixz: 0.005316277379,
      iyz: 0.0003409974741}
  roll_link:
    mass: 0.01655881194
    com: [-0.01288927284, 3.454473466e-05, -0.5475378653]
    inertia: {ixx: 0.006350142031, iyy: 0.00635078334, izz: 3.611640791e-06, ixy: 1.776100501e-06, ixz: 0.0001161618504,
      iyz: -9.706912143e-05}
  wrist_pitch_link:
    mass: 0.01147729566
    com: [-0.03540239433, 0.02806631507, 0.02253226944]
    inertia: {ixx: 2.904780011e-06, iyy: 0.0003596830633, izz: 0.0003602293175, ixy: 2.487170473e-05, ixz: -2.056131538e-05,
      iyz: 1.426463826e-06}
  wrist_yaw_link:
    mass: 0.005690786327
    com: [-0.003870849926, 0.02241123327, 0.005081707526]
    inertia: {ixx: 3.368340526e-06, iyy: 8.613210949e-06, izz: 7.475061243e-06, ixy: -2.663066689e-06, ixz: -3.785571218e-06,
      iyz: -1.585109369e-06}
  jaw_link:
    mass: 0.003588517812
    com: [-0.004082011776, 0.01954456452, -0.002108150367]
    inertia: {ixx: 5.999002377e-12, iyy: 2.338181893e-12, izz: 6.052122223e-12, ixy: 7.951533626e-13, ixz: -7.54525844e-14,
      iyz: 4.425222308e-13}
actuation:
  tool: '400006'
  joints:
    yaw: {coulomb: 0.1655098915, viscous: 2.375471987e-10, offset: -1.035205222, armature: 3.045133885e-10, smoothing: 0.64}
    pitch: {coulomb: 0.3352803766, viscous: 5.821962415e-10, offset: -0.07351610041, armature: 0.0, smoothing: 0.64}
    insertion: {coulomb: 0.7452718507, viscous: 3.398918091e-09, offset: 0.002951860924, armature: 0.5246695825,
      counterbalance: 0.184509944, smoothing: 0.08}
    roll: {coulomb: 0.00279302734, viscous: 0.001046394734, offset: -0.004877605032, armature: 0.0, spring: 0.002732387847,
      smoothing: 0.2}
    wrist_pitch: {coulomb: 0.024679935, viscous: 1.414864192e-11, armature: 0.0, spring: 0.0337788231, smoothing: 0.8}
    wrist_yaw: {coulomb: 0.001490997452, viscous: 0.006891882301, armature: 0.0, spring: 0.007143831508, smoothing: 0.2}
    jaw: {coulomb: 0.004152330068, viscous: 0.003157642242, armature: 0.0, spring: 0.003501334192, smoothing: 0.8}
  motors:
    wrist_pitch: {coulomb: 1.016351352e-09, viscous: 1.468208688e-11, offset: 0.02234143362, armature: 0.0, smoothing: 0.8}
    wrist_yaw: {coulomb: 0.007588114462, viscous: 0.00393739142, offset: -0.01376568516, armature: 0.0, smoothing: 0.2}
    jaw: {coulomb: 0.01742446248, viscous: 0.0006395693269, offset: -0.007989117179, armature: 0.0, smoothing: 0.8}
