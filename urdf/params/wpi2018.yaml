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
  base_parameters: 89
  smoothing_selection:
    method: time-split validation on the training logs
    fraction: 0.6
    factors_of_default: [1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
  date: '2026-12-15'
  metric:
    train:
    - log: wpi_psm_excitation1_2018.csv
      samples: 5599
      relative: {yaw: 0.0169, pitch: 0.0973, insertion: 0.1136, roll: 0.051, wrist_motor_1: 0.0846, wrist_motor_2: 0.1281,
        wrist_motor_3: 0.1529}
      window_relative: {yaw: 0.0176, pitch: 0.1077, insertion: 0.1113, roll: 0.0548, wrist_motor_1: 0.0855, wrist_motor_2: 0.1308,
        wrist_motor_3: 0.1813}
      rms: {yaw: 0.0156, pitch: 0.0649, insertion: 0.1088, roll: 0.0003, wrist_motor_1: 0.0025, wrist_motor_2: 0.0031,
        wrist_motor_3: 0.0034}
    validation:
    - log: wpi_psm_excitation1_2019.csv
      samples: 5599
      relative: {yaw: 0.0195, pitch: 0.1357, insertion: 0.1025, roll: 0.2127, wrist_motor_1: 0.2241, wrist_motor_2: 0.3396,
        wrist_motor_3: 0.3264}
      window_relative: {yaw: 0.0197, pitch: 0.1583, insertion: 0.0951, roll: 0.1987, wrist_motor_1: 0.2381, wrist_motor_2: 0.3459,
        wrist_motor_3: 0.3614}
      rms: {yaw: 0.018, pitch: 0.0917, insertion: 0.0972, roll: 0.0016, wrist_motor_1: 0.0073, wrist_motor_2: 0.0101,
        wrist_motor_3: 0.0091}
links:
  yaw_link:
    mass: 4.99997174
    com: [0.00266206169, 0.01531087364, 1.416489183e-19]
    inertia: {ixx: 0.0001077564833, iyy: 0.000107756555, izz: 2.949805761e-08, ixy: 4.247981337e-11, ixz: -6.207113487e-22,
      iyz: -5.106662341e-21}
  pitch_link:
    mass: 7.999976826
    com: [0.002311567326, -0.01684080921, -0.02039306606]
    inertia: {ixx: 0.1358371915, iyy: 0.04037887749, izz: 0.130270847, ixy: -0.04250337613, ixz: 0.002730744894,
      iyz: -0.007637439595}
  insertion_link:
    mass: 0.1704158509
    com: [-0.1193139067, -0.0381081784, -0.2914726598]
    inertia: {ixx: 0.01361657089, iyy: 0.01517025585, izz: 0.00197754542, ixy: -0.0005932556506, ixz: 0.004863945178,
      iyz: 0.001642301586}
  roll_link:
    mass: 0.008823890948
    com: [-0.007526873573, 0.001918116112, -0.568297302]
    inertia: {ixx: 0.003317037052, iyy: 0.003317500557, izz: 9.101330565e-07, ixy: 3.904724427e-07, ixz: 4.769338223e-05,
      iyz: -2.715450255e-05}
  wrist_pitch_link:
    mass: 0.0001000261387
    com: [0.0007401108741, 0.01786109909, 0.01337140544]
    inertia: {ixx: 2.368095663e-06, iyy: 0.0003284373453, izz: 0.0003292153388, ixy: 2.270229553e-05, ixz: -1.613973577e-05,
      iyz: 1.118318084e-06}
  wrist_yaw_link:
    mass: 0.006041154106
    com: [-0.004866351297, -0.03447547343, 0.03320698937]
    inertia: {ixx: 7.590002412e-07, iyy: 3.476308048e-06, izz: 3.641582031e-06, ixy: -1.212144275e-06, ixz: 9.715035712e-07,
      iyz: 3.703920598e-07}
  jaw_link:
    mass: 0.007202853482
    com: [0.01451459643, 0.0230268194, -0.01553303999]
    inertia: {ixx: 9.967091035e-06, iyy: 4.341024298e-06, izz: 5.630211745e-06, ixy: -1.079108832e-07, ixz: 9.474870538e-08,
      iyz: 4.941680847e-06}
actuation:
  tool: '400006'
  joints:
    yaw: {coulomb: 0.09545365923, viscous: 1.250804845e-08, offset: -0.8852378634, armature: 4.342257847e-09, dahl: 0.07384923908,
      smoothing: 0.32, dahl_shape: 20.0}
    pitch: {coulomb: 0.1959536649, viscous: 2.043778971e-09, offset: -0.08595891271, armature: 0.0, dahl: 0.140213945,
      smoothing: 0.64, dahl_shape: 20.0}
    insertion: {coulomb: 0.3911553262, viscous: 0.4120733027, offset: 0.03666071043, armature: 0.5586962737, dahl: 0.213945955,
      counterbalance: 0.1778752923, smoothing: 0.04, dahl_shape: 400.0}
    roll: {coulomb: 0.002220880743, viscous: 0.0003844457311, offset: -0.005013147609, armature: 0.0, spring: 0.001591552991,
      dahl: 0.00161595119, smoothing: 0.2, dahl_shape: 20.0}
    wrist_pitch: {coulomb: 0.00631782763, viscous: 0.0003255342343, armature: 0.0, spring: 0.0006046505406, dahl: 0.01291094639,
      smoothing: 0.2, dahl_shape: 20.0}
    wrist_yaw: {coulomb: 1.470048222e-10, viscous: 0.002645097308, armature: 0.0, spring: -0.0006985106855, dahl: 0.005012433322,
      smoothing: 0.4, dahl_shape: 20.0}
    jaw: {coulomb: 0.001963439238, viscous: 0.003261353439, armature: 0.0, spring: 0.0004682528739, dahl: 0.00104782687,
      smoothing: 0.8, dahl_shape: 20.0}
  motors:
    wrist_pitch: {coulomb: 4.946011765e-08, viscous: 0.000334786732, offset: 0.0217218078, armature: 0.0, spring: 0.000582769886,
      smoothing: 0.2}
    wrist_yaw: {coulomb: 0.009058744043, viscous: 0.003785703603, offset: -0.01400371661, armature: 0.0, spring: 0.007613396568,
      smoothing: 0.4}
    jaw: {coulomb: 0.01832427224, viscous: 0.0009630748007, offset: -0.005814366026, armature: 0.0, spring: 0.003429643173,
      smoothing: 0.8}
