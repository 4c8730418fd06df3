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
      relative: {yaw: 0.0177, pitch: 0.0983, insertion: 0.115, roll: 0.0515, wrist_motor_1: 0.0804, wrist_motor_2: 0.082,
        wrist_motor_3: 0.0605}
      window_relative: {yaw: 0.0185, pitch: 0.1074, insertion: 0.1125, roll: 0.0592, wrist_motor_1: 0.0867, wrist_motor_2: 0.0872,
        wrist_motor_3: 0.0738}
      rms: {yaw: 0.0163, pitch: 0.0656, insertion: 0.1102, roll: 0.0003, wrist_motor_1: 0.0023, wrist_motor_2: 0.002,
        wrist_motor_3: 0.0013}
    validation:
    - log: wpi_psm_excitation1_2019.csv
      samples: 5599
      relative: {yaw: 0.02, pitch: 0.1373, insertion: 0.1038, roll: 0.2119, wrist_motor_1: 0.2193, wrist_motor_2: 0.3092,
        wrist_motor_3: 0.2708}
      window_relative: {yaw: 0.0205, pitch: 0.1585, insertion: 0.0963, roll: 0.1974, wrist_motor_1: 0.2309, wrist_motor_2: 0.3122,
        wrist_motor_3: 0.2943}
      rms: {yaw: 0.0185, pitch: 0.0928, insertion: 0.0983, roll: 0.0015, wrist_motor_1: 0.0072, wrist_motor_2: 0.0092,
        wrist_motor_3: 0.0075}
links:
  yaw_link:
    mass: 1.096842107
    com: [0.008997209141, -0.0002915567818, 0.2675041638]
    inertia: {ixx: 0.01142612232, iyy: 0.01146137698, izz: 3.536642217e-05, ixy: 1.146589732e-06, ixz: 0.0006350130604,
      iyz: -2.063074259e-05}
  pitch_link:
    mass: 5.106038927
    com: [0.005057195853, -0.02527524492, -0.01604330405]
    inertia: {ixx: 0.1749439516, iyy: 0.04513018456, izz: 0.1650372941, ixy: -0.04514218862, ixz: 0.00301449001,
      iyz: -0.01011041277}
  insertion_link:
    mass: 0.241457601
    com: [-0.09842819446, -0.04116364441, -0.1108776649]
    inertia: {ixx: 2.167122437e-08, iyy: 2.676012614e-08, izz: 1.999220412e-08, ixy: -2.579386346e-09, ixz: -6.947725767e-09,
      iyz: -2.905596799e-09}
  roll_link:
    mass: 0.009457451177
    com: [0.01000203188, -0.009609328177, -0.44833074]
    inertia: {ixx: 1.997639077e-05, iyy: 1.98504696e-05, izz: 1.279485394e-07, ixy: -7.062631542e-10, ixz: -8.534789595e-09,
      iyz: -1.580590929e-06}
  wrist_pitch_link:
    mass: 0.009704509888
    com: [-0.01667885928, -0.00241818934, 0.0107688098]
    inertia: {ixx: 3.281315204e-12, iyy: 6.068955764e-12, izz: 4.986996125e-12, ixy: -3.694179693e-13, ixz: 1.77792494e-12,
      iyz: 2.904762062e-13}
  wrist_yaw_link:
    mass: 0.00482867356
    com: [-0.002084370706, -0.01929685779, 0.004825469555]
    inertia: {ixx: 6.081560637e-12, iyy: 2.501362118e-12, izz: 6.036738072e-12, ixy: -4.806693642e-13, ixz: 1.442830599e-13,
      iyz: 9.715103839e-13}
  jaw_link:
    mass: 0.005713656399
    com: [0.008898424877, 0.02069734589, -0.01368650594]
    inertia: {ixx: 6.779850837e-08, iyy: 4.192374259e-08, izz: 1.08132306e-07, ixy: 5.249038346e-08, ixz: -5.706268201e-09,
      iyz: 7.287568793e-09}
actuation:
  tool: '400006'
  joints:
    yaw: {coulomb: 0.09542303837, viscous: 5.534167028e-10, offset: -0.8690347163, armature: 8.654127985e-09, dahl: 0.07179922537,
      smoothing: 0.32, dahl_shape: 20.0}
    pitch: {coulomb: 0.1978532754, viscous: 1.660207112e-10, offset: -0.1253012648, armature: 7.669904382e-09, dahl: 0.1402747196,
      smoothing: 0.64, dahl_shape: 20.0}
    insertion: {coulomb: 0.386715449, viscous: 0.3759459963, offset: 0.08470726007, armature: 0.4647582193, dahl: 0.2220449995,
      counterbalance: 0.2517424065, smoothing: 0.04, dahl_shape: 400.0}
    roll: {coulomb: 0.002128050455, viscous: 0.0004276929724, offset: -0.005021183971, armature: 0.0, spring: 0.001647363058,
      dahl: 0.001437282959, smoothing: 0.2, dahl_shape: 20.0}
    wrist_pitch: {coulomb: 1.831668758e-09, viscous: 0.001607957002, armature: 0.0001789812389, spring: 0.002576562199,
      dahl: 0.01184121683, smoothing: 0.1, dahl_shape: 20.0}
    wrist_yaw: {coulomb: 0.0008583539845, viscous: 0.003701693977, armature: 5.829968499e-12, spring: -0.0004602326155,
      dahl: 0.002338775814, smoothing: 0.1, dahl_shape: 20.0}
    jaw: {coulomb: 0.001011751732, viscous: 0.003551054917, armature: 0.0, spring: 0.0006329337889, dahl: 0.001326950974,
      smoothing: 0.4, dahl_shape: 20.0}
  motors:
    wrist_pitch: {coulomb: 0.005133131672, viscous: 0.001549896196, offset: 0.02366527567, armature: 0.0001735979372,
      spring: 0.002483323437, dahl: 1.82300254e-10, smoothing: 0.1}
    wrist_yaw: {coulomb: 0.004951167387, viscous: 0.001930250787, offset: -0.01445177325, armature: 0.0002972188043,
      spring: 0.005684454872, dahl: 0.007674972087, smoothing: 0.1}
    jaw: {coulomb: 0.006427797268, viscous: 0.001661690121, offset: -0.005476705408, armature: 0.0001591598247,
      spring: 0.001130733464, dahl: 0.009995097387, smoothing: 0.4}
