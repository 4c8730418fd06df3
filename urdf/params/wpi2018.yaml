# Parameter set 'wpi2018': identified from a real dVRK PSM's joint logs by psm-identify
# (see docs/identification.md). Units: mass kg; com m in the link frame; inertia kg m^2
# about the com, link-frame axes. The actuation section holds friction, rotor inertia,
# springs and offsets per joint and per wrist motor (psm_model.actuation).
# Identified for the 'simplified' variant with tool 400006: its link parameters load in every
# variant, but they reproduce the measured efforts with that one.
name: wpi2018
source: 'identified by psm-identify (consistent fit) from wpi_psm_excitation1_2018.csv [:60 %]; logs: a Classic
  PSM with a 400006 instrument, recorded by Wang et al. (WPI-AIM/dvrk_dynamics_identification, RA-L 2019), wpi_psm_excitation1
  of 2018, its first 60 % (after the cut); its last 40 % held out'
identification:
  model: simplified
  tool: '400006'
  gravity: [0.0, 0.0, -9.81]
  logs: ['wpi_psm_excitation1_2018.csv [:60 %]']
  method: consistent
  solver_status: optimal
  ridge: 1.0e-06
  base_parameters: 92
  smoothing_selection:
    method: time-split validation on the training logs
    fraction: 0.6
    factors_of_default: [1.0, 2.0, 4.0, 8.0, 16.0, 32.0]
  date: '2026-12-21'
  metric:
    train:
    - log: wpi_psm_excitation1_2018.csv [:60 %]
      metric: 4hz
      samples: 3359
      relative: {yaw: 0.018, pitch: 0.0987, insertion: 0.1127, roll: 0.0534, wrist_motor_1: 0.0802, wrist_motor_2: 0.0804,
        wrist_motor_3: 0.0581}
      window_relative: {yaw: 0.0186, pitch: 0.1068, insertion: 0.112, roll: 0.0586, wrist_motor_1: 0.0865, wrist_motor_2: 0.0866,
        wrist_motor_3: 0.0647}
      rms: {yaw: 0.0164, pitch: 0.0657, insertion: 0.1101, roll: 0.0003, wrist_motor_1: 0.0024, wrist_motor_2: 0.0019,
        wrist_motor_3: 0.0013}
    validation:
    - log: wpi_psm_excitation1_2018.csv [60 %:]
      metric: 4hz
      samples: 2240
      relative: {yaw: 0.0175, pitch: 0.0976, insertion: 0.1189, roll: 0.0494, wrist_motor_1: 0.0829, wrist_motor_2: 0.0849,
        wrist_motor_3: 0.0666}
      window_relative: {yaw: 0.0182, pitch: 0.1061, insertion: 0.1168, roll: 0.0506, wrist_motor_1: 0.0794, wrist_motor_2: 0.0864,
        wrist_motor_3: 0.0575}
      rms: {yaw: 0.0164, pitch: 0.0653, insertion: 0.1105, roll: 0.0003, wrist_motor_1: 0.0024, wrist_motor_2: 0.002,
        wrist_motor_3: 0.0015}
    - log: wpi_psm_excitation1_2018.csv [60 %:]
      metric: wang2019
      samples: 2240
      relative: {yaw: 0.0586, pitch: 0.1386, insertion: 0.1586, roll: 0.0746, wrist_motor_1: 0.0996, wrist_motor_2: 0.1014,
        wrist_motor_3: 0.1006}
      window_relative: {yaw: 0.0556, pitch: 0.1476, insertion: 0.1514, roll: 0.0787, wrist_motor_1: 0.095, wrist_motor_2: 0.1053,
        wrist_motor_3: 0.0933}
      rms: {yaw: 0.0547, pitch: 0.0928, insertion: 0.1525, roll: 0.0005, wrist_motor_1: 0.0029, wrist_motor_2: 0.0024,
        wrist_motor_3: 0.0023}
    - log: wpi_psm_excitation1_2019.csv
      metric: 4hz
      samples: 5599
      relative: {yaw: 0.02, pitch: 0.1388, insertion: 0.1041, roll: 0.2088, wrist_motor_1: 0.2148, wrist_motor_2: 0.3108,
        wrist_motor_3: 0.2602}
      window_relative: {yaw: 0.0205, pitch: 0.1605, insertion: 0.0962, roll: 0.194, wrist_motor_1: 0.2262, wrist_motor_2: 0.3132,
        wrist_motor_3: 0.2832}
      rms: {yaw: 0.0185, pitch: 0.0938, insertion: 0.0986, roll: 0.0015, wrist_motor_1: 0.007, wrist_motor_2: 0.0093,
        wrist_motor_3: 0.0072}
    - log: wpi_psm_excitation1_2019.csv
      metric: wang2019
      samples: 5599
      relative: {yaw: 0.0606, pitch: 0.1643, insertion: 0.1303, roll: 0.2127, wrist_motor_1: 0.2186, wrist_motor_2: 0.3172,
        wrist_motor_3: 0.265}
      window_relative: {yaw: 0.0623, pitch: 0.1852, insertion: 0.1206, roll: 0.1988, wrist_motor_1: 0.2328, wrist_motor_2: 0.3245,
        wrist_motor_3: 0.2845}
      rms: {yaw: 0.056, pitch: 0.1112, insertion: 0.1264, roll: 0.0016, wrist_motor_1: 0.0071, wrist_motor_2: 0.0095,
        wrist_motor_3: 0.0074}
links:
  yaw_link:
    mass: 1.091620602
    com: [0.008673390663, -0.0002874209256, 0.2690026943]
    inertia: {ixx: 0.01092569165, iyy: 0.01095776326, izz: 3.217118895e-05, ixy: 1.06654022e-06, ixz: 0.0005922701728,
      iyz: -1.967418184e-05}
  pitch_link:
    mass: 5.106017372
    com: [0.00501396374, -0.02536199349, -0.01595835275]
    inertia: {ixx: 0.1750228172, iyy: 0.0448560715, izz: 0.1651311915, ixy: -0.04520694437, ixz: 0.003366268673,
      iyz: -0.01022551615}
  insertion_link:
    mass: 0.2426974925
    com: [-0.09819950065, -0.04219588386, -0.1104877041]
    inertia: {ixx: 2.166065145e-08, iyy: 2.666760488e-08, izz: 2.001736948e-08, ixy: -2.638649953e-09, ixz: -6.909184278e-09,
      iyz: -2.968847388e-09}
  roll_link:
    mass: 0.01002429953
    com: [0.01033344612, -0.007741532217, -0.4244876826]
    inertia: {ixx: 0.0001185847499, iyy: 0.0001179325164, izz: 6.613107551e-07, ixy: -4.809234491e-08, ixz: -6.445426512e-07,
      iyz: -8.79354911e-06}
  wrist_pitch_link:
    mass: 0.009228521483
    com: [-0.017563628, -0.003160911032, 0.009029221278]
    inertia: {ixx: 2.968003398e-12, iyy: 5.992077056e-12, izz: 5.272645973e-12, ixy: -5.430744791e-13, ixz: 1.564751829e-12,
      iyz: 2.917439928e-13}
  wrist_yaw_link:
    mass: 0.00539191924
    com: [-0.001230173176, -0.01962547585, 0.003650486023]
    inertia: {ixx: 6.044395384e-12, iyy: 2.225092112e-12, izz: 5.962612664e-12, ixy: -2.689867415e-13, ixz: 5.767646651e-14,
      iyz: 7.324018568e-13}
  jaw_link:
    mass: 0.006192192994
    com: [0.008756153081, 0.02043195349, -0.01351121753]
    inertia: {ixx: 1.322808025e-07, iyy: 7.299026386e-08, izz: 1.904240192e-07, ixy: 9.047429743e-08, ixz: -2.205639012e-08,
      iyz: 3.044102399e-08}
actuation:
  tool: '400006'
  joints:
    yaw: {coulomb: 0.09357276829, viscous: 1.001086069e-11, offset: -0.8667009732, armature: 4.396806619e-09, dahl: 0.07258045165,
      smoothing: 0.32, dahl_shape: 20.0}
    pitch: {coulomb: 0.1920425437, viscous: 1.734204558e-10, offset: -0.1248518693, armature: 3.900450737e-09, dahl: 0.1486360247,
      smoothing: 0.64, dahl_shape: 20.0}
    insertion: {coulomb: 0.3868462805, viscous: 0.3433738916, offset: 0.07622853053, armature: 0.4629757711, dahl: 0.2273568796,
      counterbalance: 0.2554075608, smoothing: 0.04, dahl_shape: 400.0}
    roll: {coulomb: 0.002122692519, viscous: 0.0003960828112, offset: -0.00505189423, armature: 0.0, spring: 0.001624602353,
      dahl: 0.001500862232, smoothing: 0.2, dahl_shape: 20.0}
    wrist_pitch: {coulomb: 0.005925273579, viscous: 0.001364428153, armature: 0.000187040047, spring: 0.002977991291,
      dahl: 0.01172106793, smoothing: 0.2, dahl_shape: 20.0}
    wrist_yaw: {coulomb: 0.001220427688, viscous: 0.003782435984, armature: 3.191795248e-05, spring: 8.454671998e-12,
      dahl: 0.002307875809, smoothing: 0.2, dahl_shape: 20.0}
    jaw: {coulomb: 0.001073457456, viscous: 0.003500666653, armature: 0.0, spring: 0.0007816928511, dahl: 0.001345369349,
      smoothing: 0.4, dahl_shape: 20.0}
  motors:
    wrist_pitch: {coulomb: 1.736523877e-09, viscous: 0.001315136969, offset: 0.02373780649, armature: 0.0001809768501,
      spring: 0.002870257197, dahl: 1.051185684e-10, smoothing: 0.2}
    wrist_yaw: {coulomb: 0.005769758982, viscous: 0.001488578578, offset: -0.01426023058, armature: 0.0002669672657,
      spring: 0.005611547007, dahl: 0.007191684536, smoothing: 0.2}
    jaw: {coulomb: 0.006310937611, viscous: 0.001668270034, offset: -0.005428251575, armature: 0.0001513624006,
      spring: 0.0008456265233, dahl: 0.01022052289, smoothing: 0.4}
