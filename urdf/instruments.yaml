# The dVRK instrument catalogue: every tool file of sawIntuitiveResearchKit (share/tool/*.json,
# commit 9e535e6, 2026-04-17) as numbers, one entry per file. Read by urdf/psm.urdf.xacro
# (xacro.load_yaml) and by psm_model/description/instruments.py; checked against the tool
# files by tests/description/test_instruments.py.
#
# Keys: the part number; the "(Geared)" file of a part number that has two files is keyed
# "<part>-geared" (it differs from the plain one only in the coupling's roll row).
#
# Each entry:
#   part_number, name, generation (Classic | S), source (the tool file), snake_like;
#   rows: the modified-DH (Craig) rows that follow the arm's insertion row, each
#     Rx(alpha) Tx(a) Rz(q + theta_offset) Tz(d) [rad, m], with the joint limits [rad];
#     joint is the URDF joint name. The snake-like 5 mm tools (400117, 420117, 400143) have
#     four wrist rows: the first of each pair (wrist_pitch, wrist_yaw) is actuated, and a row
#     with "mimic: J" follows joint J with multiplier 1 (the tool file's wrist_pitch1 /
#     wrist_yaw1 / wrist_yaw2 / wrist_pitch2 are kept as file_joint; saw's
#     robManipulatorPSMSnake constrains q4 = q7 and q5 = q6, i.e. wrist_pitch2 = wrist_pitch
#     and wrist_yaw2 = wrist_yaw);
#   jaw_limits [rad];
#   tooltip_offset: the 4 x 4 transform from the last DH frame to the controller's control
#     point (measured_cp) [m];
#   coupling: the 4 x 4 actuator_to_joint_position matrix (rows and columns roll,
#     wrist_pitch, wrist_yaw, jaw), as in the file.
#
# Exact values: the tool files round pi/2 to 1.5708 and sqrt(1/2) to 0.7071 in the DH angles
# (alpha, theta_offset) and in tooltip_offset; here those entries hold the exact values
# +-1.5707963267948966 (pi/2) and +-0.7071067811865476 (sqrt(1/2)). Every other number
# (lengths, joint and jaw limits, coupling) is the file's, unchanged.
source: "jhu-dvrk/sawIntuitiveResearchKit share/tool/*.json, commit 9e535e6 (2026-04-17)"
instruments:
  "400001":
    part_number: "400001"
    name: "Potts Scissors"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/POTTS_SCISSORS_400001.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.698132, 0.5236]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400003":
    part_number: "400003"
    name: "Small Clip Applier"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/SMALL_CLIP_APPLIER_400003.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 0.698132]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8349, -0.5956, -0.5956]
      - [0.0, 0.0, 1.1913, -1.1913]
  "400006":
    part_number: "400006"
    name: "Large Needle Driver"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/LARGE_NEEDLE_DRIVER_400006.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.698132, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400007":
    part_number: "400007"
    name: "Round Tip Scissors"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/ROUND_TIP_SCISSORS_400007.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.698132, 0.698132]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400033":
    part_number: "400033"
    name: "Black Diamond Micro Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/MICRO_FORCEPS_400033.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400035":
    part_number: "400035"
    name: "Round Tooth Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/ROUND_TOOTH_FORCEPS_400035.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.698132, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400036":
    part_number: "400036"
    name: "DeBakey Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/DEBAKEY_FORCEPS_400036.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400048":
    part_number: "400048"
    name: "Long Tip Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/LONG_TIP_FORCEPS_400048.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400049":
    part_number: "400049"
    name: "Cadiere Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/CADIERE_FORCEPS_400049.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400093":
    part_number: "400093"
    name: "Prograsp Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/PROGRASP_FORCEPS_400093.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5631, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.5068, -0.5135, -0.5135]
      - [0.0, 0.0, -0.5279, 0.5279]
  "400117":
    part_number: "400117"
    name: "5mm Needle Driver"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/NEEDLE_DRIVER_400117.json"
    snake_like: true
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4024, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, file_joint: wrist_pitch1, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-0.3927, 0.3927]}
      - {joint: wrist_yaw, file_joint: wrist_yaw1, alpha: -1.5707963267948966, a: 0.0034, d: 0.0, theta_offset: 0.0, limits: [-0.3927, 0.3927]}
      - {joint: wrist_yaw2, alpha: 0.0, a: 0.0034, d: 0.0, theta_offset: 0.0, limits: [-0.3927, 0.3927], mimic: wrist_yaw}
      - {joint: wrist_pitch2, alpha: 1.5707963267948966, a: 0.0034, d: 0.0, theta_offset: 1.5707963267948966, limits: [-0.3927, 0.3927], mimic: wrist_pitch}
    jaw_limits: [-0.349066, 0.872665]
    tooltip_offset:
      - [0.7071067811865476, 0.7071067811865476, 0.0, 0.0]
      - [0.0, 0.0, -1.0, -0.0171]
      - [-0.7071067811865476, 0.7071067811865476, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5, 0.0, 0.0, 0.0]
      - [0.0, 0.0, -0.1929, -0.1929]
      - [0.0, 0.0, -0.1929, 0.1929]
      - [0.0, -1.258, 0.0, 0.0]
  "400127":
    part_number: "400127"
    name: "Bowel Grasper"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/BOWEL_GRASPER_400127.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5575, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.5, 0.368243, 0.368243]
      - [0.0, 0.0, -0.736486, 0.736486]
  "400143":
    part_number: "400143"
    name: "5mm Maryland Dissector"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/MARYLAND_DISSECTOR_400143.json"
    snake_like: true
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4024, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, file_joint: wrist_pitch1, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-0.3927, 0.3927]}
      - {joint: wrist_yaw, file_joint: wrist_yaw1, alpha: -1.5707963267948966, a: 0.0034, d: 0.0, theta_offset: 0.0, limits: [-0.3927, 0.3927]}
      - {joint: wrist_yaw2, alpha: 0.0, a: 0.0034, d: 0.0, theta_offset: 0.0, limits: [-0.3927, 0.3927], mimic: wrist_yaw}
      - {joint: wrist_pitch2, alpha: 1.5707963267948966, a: 0.0034, d: 0.0, theta_offset: 1.5707963267948966, limits: [-0.3927, 0.3927], mimic: wrist_pitch}
    jaw_limits: [-0.349066, 0.872665]
    tooltip_offset:
      - [0.7071067811865476, 0.7071067811865476, 0.0, 0.0]
      - [0.0, 0.0, -1.0, -0.0269]
      - [-0.7071067811865476, 0.7071067811865476, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5, 0.0, 0.0, 0.0]
      - [0.0, 0.0, -0.1929, -0.1929]
      - [0.0, 0.0, -0.1929, 0.1929]
      - [0.0, -1.258, 0.0, 0.0]
  "400172":
    part_number: "400172"
    name: "Maryland Bipolar Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/MARYLAND_BIPOLAR_FORCEPS_400172.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.5708, 1.5708]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.563233, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.630273, 0.457982, 0.457982]
      - [0.0, 0.0, -0.915964, 0.915964]
  "400178":
    part_number: "400178"
    name: "Curved Scissors"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/CURVED_SCISSORS_400178.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400179":
    part_number: "400179"
    name: "Monopolar Curved Scissors"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/MONOPOLAR_CURVED_SCISSORS_400179.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400181":
    part_number: "400181"
    name: "Resano Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/RESANO_FORCEPS_400181.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400183":
    part_number: "400183"
    name: "Permanent Cautery Hook"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/PERMANENT_CAUTERY_HOOK_400183.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0093, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.4835, 1.4835]}
    jaw_limits: [0.0, 0.5]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.1353, 0.0, 0.0]
      - [0.0, 0.7827, -1.0582, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
  "400184":
    part_number: "400184"
    name: "Permanent Cautery Spatula"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/PERMANENT_CAUTERY_SPATULA_400184.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0093, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.4835, 1.4835]}
    jaw_limits: [0.0, 0.5]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.1353, 0.0, 0.0]
      - [0.0, 0.7827, -1.0582, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
  "400189":
    part_number: "400189"
    name: "Double Fenestrated Grasper"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/DOUBLE_FENESTRATED_GRASPER_400189.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5575, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.5, 0.368243, 0.368243]
      - [0.0, 0.0, -0.736486, 0.736486]
  "400194":
    part_number: "400194"
    name: "Mega Needle Driver"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/MEGA_NEEDLE_DRIVER_400194.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0112, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5575, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.456081, 0.368243, 0.368243]
      - [0.0, 0.0, -0.736486, 0.736486]
  "400205":
    part_number: "400205"
    name: "Fenestrated Bipolar Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/FENESTRATED_BIPOLAR_FORCEPS_400205.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.5708, 1.5708]}
    jaw_limits: [-0.698132, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.563233, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.630273, 0.457982, 0.457982]
      - [0.0, 0.0, -0.915964, 0.915964]
  "400207":
    part_number: "400207"
    name: "Tenaculum Forceps"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/TENACULUM_FORCEPS_400207.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5575, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.5, 0.368243, 0.368243]
      - [0.0, 0.0, -0.736486, 0.736486]
  "400208":
    part_number: "400208"
    name: "Thoracic Grasper"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/THORACIC_GRASPER_400208.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5575, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.5, 0.368243, 0.368243]
      - [0.0, 0.0, -0.736486, 0.736486]
  "400230":
    part_number: "400230"
    name: "Large Clip Applier"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/LARGE_CLIP_APPLIER_400230.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2741, 1.2741]}
    jaw_limits: [-0.349066, 0.785398]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.563131, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.506756, 0.513513, 0.513513]
      - [0.0, 0.0, 0.527898, -0.52789]
  "400296":
    part_number: "400296"
    name: "Large Suturecut Needle Driver"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/LRG_SUTURECUT_NEEDLE_DRIVER_400296.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 0.7854]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "400309":
    part_number: "400309"
    name: "Mega Suturecut Needle Driver"
    generation: Classic
    source: "sawIntuitiveResearchKit share/tool/MEGA_SUTURECUT_NEEDLE_DRIVER_400309.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4162, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.01, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5575, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.579399, 0.467811, 0.467811]
      - [0.0, 0.0, -0.935622, 0.935622]
  "410298":
    part_number: "410298"
    name: "Stapler 45"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/STAPLER_45_410298.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.41557, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-0.5236, 0.5236]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-0.5236, 0.5236]}
    jaw_limits: [-0.2, 0.349]
    tooltip_offset:
      - [1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.529411, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.3, 0.0]
      - [0.0, 0.0, 0.0, 0.3]
      - [0.0, 0.157832, -0.035139, -0.035139]
  "420001":
    part_number: "420001"
    name: "Potts Scissors"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/POTTS_SCISSORS_420001.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.698132, 0.5236]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420006":
    part_number: "420006"
    name: "Large Needle Driver"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/LARGE_NEEDLE_DRIVER_420006.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420006-geared":
    part_number: "420006"
    name: "Large Needle Driver (Geared)"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/LARGE_NEEDLE_DRIVER_420006_GEARED.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [1.5333, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420007":
    part_number: "420007"
    name: "Round Tip Scissors"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/ROUND_TIP_SCISSORS_420007.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.698132, 0.698132]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420033":
    part_number: "420033"
    name: "Black Diamond Micro Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/MICRO_FORCEPS_420033.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420036":
    part_number: "420036"
    name: "DeBakey Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/DEBAKEY_FORCEPS_420036.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420048":
    part_number: "420048"
    name: "Long Tip Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/LONG_TIP_FORCEPS_420048.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420049":
    part_number: "420049"
    name: "Cadiere Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/CADIERE_FORCEPS_420049.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420093":
    part_number: "420093"
    name: "Prograsp Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/PROGRASP_FORCEPS_420093.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5631, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.5068, -0.5135, -0.5135]
      - [0.0, 0.0, -0.5279, 0.5279]
  "420093-geared":
    part_number: "420093"
    name: "Prograsp Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/PROGRASP_FORCEPS_420093_GEARED.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [1.5333, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.5068, -0.5135, -0.5135]
      - [0.0, 0.0, -0.5279, 0.5279]
  "420117":
    part_number: "420117"
    name: "5mm Needle Driver"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/NEEDLE_DRIVER_420117.json"
    snake_like: true
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.4532, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, file_joint: wrist_pitch1, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-0.3927, 0.3927]}
      - {joint: wrist_yaw, file_joint: wrist_yaw1, alpha: -1.5707963267948966, a: 0.0034, d: 0.0, theta_offset: 0.0, limits: [-0.3927, 0.3927]}
      - {joint: wrist_yaw2, alpha: 0.0, a: 0.0034, d: 0.0, theta_offset: 0.0, limits: [-0.3927, 0.3927], mimic: wrist_yaw}
      - {joint: wrist_pitch2, alpha: 1.5707963267948966, a: 0.0034, d: 0.0, theta_offset: 1.5707963267948966, limits: [-0.3927, 0.3927], mimic: wrist_pitch}
    jaw_limits: [-0.349066, 0.872665]
    tooltip_offset:
      - [0.7071067811865476, 0.7071067811865476, 0.0, 0.0]
      - [0.0, 0.0, -1.0, -0.0171]
      - [-0.7071067811865476, 0.7071067811865476, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5, 0.0, 0.0, 0.0]
      - [0.0, 0.0, -0.1929, -0.1929]
      - [0.0, 0.0, -0.1929, 0.1929]
      - [0.0, -1.258, 0.0, 0.0]
  "420172":
    part_number: "420172"
    name: "Maryland Bipolar Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/MARYLAND_BIPOLAR_FORCEPS_420172.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.5708, 1.5708]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.563233, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.630273, 0.457982, 0.457982]
      - [0.0, 0.0, -0.915964, 0.915964]
  "420178":
    part_number: "420178"
    name: "Curved Scissors"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/CURVED_SCISSORS_420178.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420179":
    part_number: "420179"
    name: "Monopolar Curved Scissors"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/MONOPOLAR_CURVED_SCISSORS_420179.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420181":
    part_number: "420181"
    name: "Resano Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/RESANO_FORCEPS_420181.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420183":
    part_number: "420183"
    name: "Permanent Cautery Hook"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/PERMANENT_CAUTERY_HOOK_420183.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0093, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.4835, 1.4835]}
    jaw_limits: [0.0, 0.5]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.1353, 0.0, 0.0]
      - [0.0, 0.7827, -1.0582, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
  "420183-geared":
    part_number: "420183"
    name: "Permanent Cautery Hook (Geared)"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/PERMANENT_CAUTERY_HOOK_420183_GEARED.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0093, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.4835, 1.4835]}
    jaw_limits: [0.0, 0.5]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [1.5333, 0.0, 0.0, 0.0]
      - [0.0, 1.1353, 0.0, 0.0]
      - [0.0, 0.7827, -1.0582, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
  "420184":
    part_number: "420184"
    name: "Permanent Cautery Spatula"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/PERMANENT_CAUTERY_SPATULA_420184.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0093, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.4835, 1.4835]}
    jaw_limits: [0.0, 0.5]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.1353, 0.0, 0.0]
      - [0.0, 0.7827, -1.0582, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
  "420194":
    part_number: "420194"
    name: "Mega Needle Driver"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/MEGA_NEEDLE_DRIVER_420194.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0112, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5575, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.456081, 0.368243, 0.368243]
      - [0.0, 0.0, -0.736486, 0.736486]
  "420194-geared":
    part_number: "420194"
    name: "Mega Needle Driver (Geared)"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/MEGA_NEEDLE_DRIVER_420194_GEARED.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0112, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [1.5333, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.456081, 0.368243, 0.368243]
      - [0.0, 0.0, -0.736486, 0.736486]
  "420205":
    part_number: "420205"
    name: "Fenestrated Bipolar Forceps"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/FENESTRATED_BIPOLAR_FORCEPS_420205.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.5708, 1.5708]}
    jaw_limits: [-0.698132, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.563233, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.630273, 0.457982, 0.457982]
      - [0.0, 0.0, -0.915964, 0.915964]
  "420230":
    part_number: "420230"
    name: "Large Clip Applier"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/LARGE_CLIP_APPLIER_420230.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2741, 1.2741]}
    jaw_limits: [-0.349066, 0.785398]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.563131, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.506756, 0.513513, 0.513513]
      - [0.0, 0.0, 0.527898, -0.52789]
  "420296":
    part_number: "420296"
    name: "Large Suturecut Needle Driver"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/LARGE_SUTURECUT_NEEDLEDRIVER_420296.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.5379, 4.5379]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0091, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 0.7854]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5632, 0.0, 0.0, 0.0]
      - [0.0, 1.0186, 0.0, 0.0]
      - [0.0, -0.8306, 0.6089, 0.6089]
      - [0.0, 0.0, -1.2177, 1.2177]
  "420309":
    part_number: "420309"
    name: "Mega Suturecut Needle Driver"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/MEGA_SUTURECUT_NEEDLE_DRIVER_420309.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.01, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.5575, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.579399, 0.467811, 0.467811]
      - [0.0, 0.0, -0.935622, 0.935622]
  "420309-geared":
    part_number: "420309"
    name: "Mega Suturecut Needle Driver (Geared)"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/MEGA_SUTURECUT_NEEDLE_DRIVER_420309_GEARED.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.01, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.3963, 1.3963]}
    jaw_limits: [-0.349066, 1.39626]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [1.5333, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.579399, 0.467811, 0.467811]
      - [0.0, 0.0, -0.935622, 0.935622]
  "420327":
    part_number: "420327"
    name: "Medium-large Clip Applier"
    generation: S
    source: "sawIntuitiveResearchKit share/tool/MEDIUM-LARGE_CLIP_APPLIER_420327.json"
    snake_like: false
    rows:
      - {joint: roll, alpha: 0.0, a: 0.0, d: 0.467, theta_offset: 0.0, limits: [-4.4506, 4.4506]}
      - {joint: wrist_pitch, alpha: -1.5707963267948966, a: 0.0, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2217, 1.2217]}
      - {joint: wrist_yaw, alpha: -1.5707963267948966, a: 0.0107, d: 0.0, theta_offset: -1.5707963267948966, limits: [-1.2741, 1.2741]}
    jaw_limits: [-0.349066, 0.733038]
    tooltip_offset:
      - [0.0, -1.0, 0.0, 0.0]
      - [0.0, 0.0, 1.0, 0.0]
      - [-1.0, 0.0, 0.0, 0.0]
      - [0.0, 0.0, 0.0, 1.0]
    coupling:
      - [-1.563131, 0.0, 0.0, 0.0]
      - [0.0, 1.0, 0.0, 0.0]
      - [0.0, -0.506756, 0.513513, 0.513513]
      - [0.0, 0.0, 0.527898, -0.52789]
