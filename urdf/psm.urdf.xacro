<?xml version="1.0"?>
<!--
  da Vinci Research Kit PSM (Classic or Si arm) with any catalogued dVRK instrument, for
  Pinocchio (mimic=True), yourdfpy and any URDF consumer. Arm dimensions: psm_dimensions.xacro;
  instruments: instruments.yaml. Frames: docs/model.md.

  xacro arguments:
    model    full (parallelogram bars and carrier as joints mimicking pitch) | simplified
             (the RBE501 report's serial chain, Table 2)
    tool     a part of instruments.yaml (default 400006, Large Needle Driver; listed by psm-urdf list-tools option)
    arm      classic (default) | si (the PSM Si: its insertion offset and limits)
    prefix   prepended to every link and joint name (default: none)
    params   path of an inertial parameter set (YAML; default: params/rbe501.yaml)
    instruments  path of the instrument catalogue (default: instruments.yaml beside this file;
             psm_model's renderer passes an extract holding the one entry it renders)

  Link frames are the dVRK modified-DH frames; rcm_link (the root) is the DH base frame at the
  remote centre of motion. tool_cp_link is the dVRK controller's control point (measured_cp: the
  instrument's DH rows followed by its tooltip_offset); tool_tip_link is tool_cp_link moved
  L_yaw2tip = 0.0102 m along its z (the report's and dvrk_model's tool tip).
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="psm">
  <xacro:arg name="model" default="full"/>
  <xacro:arg name="tool" default="400006"/>
  <xacro:arg name="arm" default="classic"/>
  <xacro:arg name="prefix" default=""/>
  <xacro:arg name="params" default=""/>
  <xacro:arg name="instruments" default=""/>

  <xacro:include filename="psm_dimensions.xacro"/>

  <xacro:property name="model" value="$(arg model)"/>
  <xacro:property name="tool" value="$(arg tool)"/>
  <xacro:property name="arm" value="$(arg arm)"/>
  <xacro:property name="prefix" value="$(arg prefix)"/>
    <xacro:property name="params_path" value="$(arg params)"/>
  <xacro:property name="params" value="${xacro.load_yaml(params_path if params_path else 'params/rbe501.yaml')}"/>
  <xacro:property name="inertials" value="${params['links']}"/>
  <xacro:property name="full" value="${model == 'full'}"/>

  <xacro:unless value="${model in ['full', 'simplified']}">
    <xacro:unknown_model_argument_valid_choices_are_full_simplified/>
  </xacro:unless>
  <xacro:unless value="${arm in ['classic', 'si']}">
    ${xacro.fatal("unknown arm argument '" + arm + "'; valid choices: classic, si")}
  </xacro:unless>
  <xacro:property name="instruments_path" value="$(arg instruments)"/>
  <xacro:property name="instruments"
                  value="${xacro.load_yaml(instruments_path if instruments_path else 'instruments.yaml')['instruments']}"/>
  <xacro:unless value="${str(tool) in instruments}">
    ${xacro.fatal("unknown tool argument '" + str(tool) + "'; valid choices: " + ', '.join(sorted(instruments)))}
  </xacro:unless>
  <xacro:property name="instrument" value="${instruments[str(tool)]}"/>

  <!-- the arm's figures (psm_dimensions.xacro) -->
  <xacro:property name="L_rcc" value="${L_rcc_si if arm == 'si' else L_rcc_classic}"/>
  <xacro:property name="yaw_limit" value="${yaw_limit_si if arm == 'si' else yaw_limit_classic}"/>
  <xacro:property name="pitch_lower" value="${pitch_lower_si if arm == 'si' else pitch_lower_classic}"/>
  <xacro:property name="pitch_upper" value="${pitch_upper_si if arm == 'si' else pitch_upper_classic}"/>
  <xacro:property name="insertion_upper" value="${insertion_upper_si if arm == 'si' else insertion_upper_classic}"/>
  <xacro:property name="shaft_radius" value="${0.0025 if instrument['snake_like'] else 0.0042}"/>

  <!-- ===================== helpers ===================== -->
  <xacro:macro name="colour" params="name rgba">
    <material name="${prefix}${name}"><color rgba="${rgba}"/></material>
  </xacro:macro>
  <xacro:colour name="rcm_red" rgba="0.9 0.1 0.1 0.6"/>
  <xacro:colour name="base_grey" rgba="0.35 0.35 0.38 1"/>
  <xacro:colour name="yaw_blue" rgba="0.20 0.40 0.80 1"/>
  <xacro:colour name="back_orange" rgba="0.95 0.55 0.10 1"/>
  <xacro:colour name="front_yellow" rgba="0.95 0.85 0.20 1"/>
  <xacro:colour name="bottom_green" rgba="0.20 0.70 0.30 1"/>
  <xacro:colour name="top_teal" rgba="0.10 0.65 0.65 1"/>
  <xacro:colour name="carrier_purple" rgba="0.55 0.30 0.75 1"/>
  <xacro:colour name="pitch_orange" rgba="0.95 0.55 0.10 1"/>
  <xacro:colour name="housing_white" rgba="0.92 0.92 0.90 1"/>
  <xacro:colour name="shaft_black" rgba="0.10 0.10 0.12 1"/>
  <xacro:colour name="wrist_silver" rgba="0.75 0.75 0.78 1"/>
  <xacro:colour name="wrist_gold" rgba="0.85 0.70 0.30 1"/>
  <xacro:colour name="jaw_pink" rgba="0.90 0.40 0.60 1"/>

  <!-- a URDF <inertial> from a parameter-set entry; scale multiplies mass and inertia and
       (dx, dy, dz) is added to the centre of mass (m, link frame) -->
  <xacro:macro name="inertial_from" params="entry scale:=1.0 dx:=0.0 dy:=0.0 dz:=0.0">
    <inertial>
      <origin xyz="${entry['com'][0] + dx} ${entry['com'][1] + dy} ${entry['com'][2] + dz}" rpy="0 0 0"/>
      <mass value="${entry['mass'] * scale}"/>
      <inertia ixx="${entry['inertia']['ixx'] * scale}" ixy="${entry['inertia']['ixy'] * scale}"
               ixz="${entry['inertia']['ixz'] * scale}" iyy="${entry['inertia']['iyy'] * scale}"
               iyz="${entry['inertia']['iyz'] * scale}" izz="${entry['inertia']['izz'] * scale}"/>
    </inertial>
  </xacro:macro>

  <!-- a cylinder of radius r between points (x0, y0, z0) and (x1, y1, z1) of the link frame -->
  <xacro:macro name="rod" params="x0 y0 z0 x1 y1 z1 r colour">
    <xacro:property name="dx" value="${x1 - x0}"/>
    <xacro:property name="dy" value="${y1 - y0}"/>
    <xacro:property name="dz" value="${z1 - z0}"/>
    <visual>
      <origin xyz="${(x0 + x1) / 2} ${(y0 + y1) / 2} ${(z0 + z1) / 2}"
              rpy="0 ${atan2(sqrt(dx * dx + dy * dy), dz)} ${atan2(dy, dx)}"/>
      <geometry><cylinder radius="${r}" length="${sqrt(dx * dx + dy * dy + dz * dz)}"/></geometry>
      <material name="${prefix}${colour}"/>
    </visual>
  </xacro:macro>

  <xacro:macro name="block" params="xyz size colour rpy:='0 0 0'">
    <visual>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <geometry><box size="${size}"/></geometry>
      <material name="${prefix}${colour}"/>
    </visual>
  </xacro:macro>

  <!-- joint friction: the joint-side viscous [N m s/rad; N s/m] and Coulomb [N m; N] terms of the
       set's actuation section, when it has one, as URDF <dynamics damping friction> (the wrist's
       motor-side terms act through the instrument coupling and have no per-joint form) -->
  <xacro:property name="joint_friction"
                  value="${params['actuation']['joints'] if 'actuation' in params and params['actuation'] and 'joints' in params['actuation'] else python.dict()}"/>
  <xacro:macro name="joint_dynamics" params="name">
    <xacro:if value="${name in joint_friction}">
      <xacro:property name="friction_entry" value="${joint_friction[name]}"/>
      <dynamics damping="${friction_entry['viscous'] if 'viscous' in friction_entry else 0.0}"
                friction="${friction_entry['coulomb'] if 'coulomb' in friction_entry else 0.0}"/>
    </xacro:if>
  </xacro:macro>

  <xacro:macro name="revolute" params="name parent child xyz rpy lower upper">
    <joint name="${prefix}${name}" type="revolute">
      <parent link="${prefix}${parent}"/>
      <child link="${prefix}${child}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${lower}" upper="${upper}" effort="${effort_limit}" velocity="${velocity_limit}"/>
      <xacro:joint_dynamics name="${name}"/>
    </joint>
  </xacro:macro>

  <!-- a parallelogram joint: revolute with pitch's limits, mimicking pitch -->
  <xacro:macro name="pgm_joint" params="name parent child xyz multiplier rpy:='0 0 0'">
    <joint name="${prefix}${name}" type="revolute">
      <parent link="${prefix}${parent}"/>
      <child link="${prefix}${child}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${pitch_lower if float(multiplier) > 0 else -pitch_upper}"
             upper="${pitch_upper if float(multiplier) > 0 else -pitch_lower}"
             effort="${effort_limit}" velocity="${velocity_limit}"/>
      <mimic joint="${prefix}pitch" multiplier="${multiplier}" offset="0"/>
    </joint>
  </xacro:macro>

  <!-- ===================== base and yaw ===================== -->
  <link name="${prefix}rcm_link">
    <visual>
      <geometry><sphere radius="0.008"/></geometry>
      <material name="${prefix}rcm_red"/>
    </visual>
  </link>

  <!-- the fixed part of the arm that carries the yaw axis (above the pivot, along -y) -->
  <link name="${prefix}base_link">
    <xacro:block xyz="-0.0295 ${-pgm_A_z - 0.12} 0" size="0.10 0.12 0.10" colour="base_grey"/>
  </link>
  <joint name="${prefix}base_fixed" type="fixed">
    <parent link="${prefix}rcm_link"/>
    <child link="${prefix}base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <xacro:revolute name="yaw" parent="base_link" child="yaw_link" xyz="0 0 0"
                  rpy="0 ${-pi/2} ${pi/2}" lower="${-yaw_limit}" upper="${yaw_limit}"/>
  <link name="${prefix}yaw_link">
    <xacro:inertial_from entry="${inertials['yaw_link']}"/>
    <!-- yaw frame: z is the yaw axis, through the RCM up to the parallelogram pivot -->
    <xacro:rod x0="0" y0="${pgm_A_y}" z0="${pgm_F_z - 0.03}" x1="0" y1="${pgm_A_y}" z1="${pgm_A_z + 0.05}"
               r="0.035" colour="yaw_blue"/>
    <xacro:rod x0="0" y0="0" z0="${pgm_A_z + 0.05}" x1="0" y1="${pgm_A_y}" z1="${pgm_A_z + 0.05}"
               r="0.02" colour="yaw_blue"/>
  </link>

  <!-- ===================== pitch: simplified ===================== -->
  <xacro:unless value="${full}">
    <xacro:revolute name="pitch" parent="yaw_link" child="pitch_link" xyz="0 0 0"
                    rpy="${-pi/2} ${-pi/2} 0" lower="${pitch_lower}" upper="${pitch_upper}"/>
    <link name="${prefix}pitch_link">
      <xacro:inertial_from entry="${inertials['pitch_link']}"/>
      <!-- the pitch frame: x points back to the pivot, -y down the tool; one bar for the body -->
      <xacro:rod x0="${pgm_A_z}" y0="0" z0="${pgm_A_y}" x1="${pgm_A_z}" y1="${L_rcc}" z1="${pgm_A_y}"
                 r="0.012" colour="pitch_orange"/>
      <xacro:rod x0="${pgm_A_z}" y0="${L_rcc}" z0="${pgm_A_y}" x1="0" y1="${L_rcc}" z1="${pgm_A_y}"
                 r="0.012" colour="pitch_orange"/>
    </link>
    <xacro:property name="insertion_parent" value="pitch_link"/>
    <xacro:property name="insertion_xyz" value="0 ${L_rcc} 0"/>
  </xacro:unless>

  <!-- ===================== pitch: full parallelogram (Classic) ===================== -->
  <xacro:if value="${full and arm == 'classic'}">
    <!-- weights of the link-2 split, and the pitch_link centre of mass seen from each body -->
    <xacro:property name="len_sum" value="${len_back_bar + len_front_bar + len_bottom_bar + len_top_bar + len_carrier}"/>
    <xacro:property name="p2" value="${inertials['pitch_link']}"/>
    <!-- origins of the five bodies in the pitch frame at zero pitch: R_p^T (x, y, z) = (z, x, y) -->
    <xacro:property name="oA" value="${[pgm_A_z, pgm_A_x, pgm_A_y]}"/>
    <xacro:property name="oF" value="${[pgm_F_z, pgm_A_x, pgm_A_y]}"/>
    <xacro:property name="oB" value="${[pgm_A_z + pgm_B_x, pgm_A_x + pgm_B_y, pgm_A_y + pgm_B_z]}"/>
    <xacro:property name="oT" value="${[pgm_A_z + pgm_T_x, pgm_A_x + pgm_T_y, pgm_A_y + pgm_T_z]}"/>
    <xacro:property name="oC" value="${[pgm_B_x, pgm_B_y, pgm_B_z]}"/>

    <!-- the actuated pitch joint turns the back bar about its pivot -->
    <xacro:revolute name="pitch" parent="yaw_link" child="back_bar_link"
                    xyz="${pgm_A_x} ${pgm_A_y} ${pgm_A_z}" rpy="${-pi/2} ${-pi/2} 0"
                    lower="${pitch_lower}" upper="${pitch_upper}"/>
    <link name="${prefix}back_bar_link">
      <xacro:inertial_from entry="${p2}" scale="${len_back_bar / len_sum}"
                           dx="${-oA[0]}" dy="${-oA[1]}" dz="${-oA[2]}"/>
      <xacro:rod x0="0" y0="0" z0="0" x1="${pgm_T_x}" y1="${pgm_T_y}" z1="${pgm_T_z}"
                 r="0.012" colour="back_orange"/>
    </link>

    <xacro:pgm_joint name="pitch_front_bar" parent="yaw_link" child="front_bar_link"
                     xyz="${pgm_A_x} ${pgm_A_y} ${pgm_F_z}" rpy="${-pi/2} ${-pi/2} 0" multiplier="1"/>
    <link name="${prefix}front_bar_link">
      <xacro:inertial_from entry="${p2}" scale="${len_front_bar / len_sum}"
                           dx="${-oF[0]}" dy="${-oF[1]}" dz="${-oF[2]}"/>
      <xacro:rod x0="0" y0="0" z0="0" x1="${pgm_T_x}" y1="${pgm_T_y}" z1="${pgm_T_z}"
                 r="0.010" colour="front_yellow"/>
    </link>

    <xacro:pgm_joint name="pitch_bottom_bar" parent="back_bar_link" child="bottom_bar_link"
                     xyz="${pgm_B_x} ${pgm_B_y} ${pgm_B_z}" multiplier="-1"/>
    <link name="${prefix}bottom_bar_link">
      <xacro:inertial_from entry="${p2}" scale="${len_bottom_bar / len_sum}"
                           dx="${-oB[0]}" dy="${-oB[1]}" dz="${-oB[2]}"/>
      <xacro:rod x0="0" y0="0" z0="0" x1="${pgm_C_x}" y1="${pgm_C_y}" z1="${pgm_C_z}"
                 r="0.012" colour="bottom_green"/>
    </link>

    <xacro:pgm_joint name="pitch_top_bar" parent="back_bar_link" child="top_bar_link"
                     xyz="${pgm_T_x} ${pgm_T_y} ${pgm_T_z}" multiplier="-1"/>
    <link name="${prefix}top_bar_link">
      <xacro:inertial_from entry="${p2}" scale="${len_top_bar / len_sum}"
                           dx="${-oT[0]}" dy="${-oT[1]}" dz="${-oT[2]}"/>
      <xacro:rod x0="0" y0="0" z0="0" x1="${pgm_C_x}" y1="${pgm_C_y}" z1="${pgm_C_z}"
                 r="0.010" colour="top_teal"/>
    </link>

    <xacro:pgm_joint name="pitch_carrier" parent="bottom_bar_link" child="carrier_link"
                     xyz="${pgm_C_x} ${pgm_C_y} ${pgm_C_z}" multiplier="1"/>
    <link name="${prefix}carrier_link">
      <xacro:inertial_from entry="${p2}" scale="${len_carrier / len_sum}"
                           dx="${-oC[0]}" dy="${-oC[1]}" dz="${-oC[2]}"/>
      <!-- the carrier runs along the insertion axis, beside the instrument -->
      <xacro:rod x0="0" y0="0" z0="0" x1="${-pgm_B_x}" y1="${L_rcc - pgm_B_y}" z1="0"
                 r="0.010" colour="carrier_purple"/>
      <xacro:block xyz="${-pgm_B_x} ${L_rcc - pgm_B_y - len_carrier / 2} ${-pgm_B_z + 0.02}"
                   size="0.02 ${len_carrier} 0.012" colour="carrier_purple"/>
    </link>
    <xacro:property name="insertion_parent" value="carrier_link"/>
    <!-- the DH insertion origin (0, L_rcc, 0) in the pitch frame, seen from the carrier at B -->
    <xacro:property name="insertion_xyz" value="${-pgm_B_x} ${L_rcc - pgm_B_y} ${-pgm_B_z}"/>
  </xacro:if>

  <!-- ===================== pitch: full parallelogram (Si) ===================== -->
  <!--
    The PSM Si's chain of PSM_Si_physical.json ([SIGC], psm_dimensions.xacro): pitch turns the
    first bar about its pivot P1; the second bar (mimic x -1) keeps its orientation; the third
    (mimic x +1), which carries the instrument, turns with pitch. Every bar frame has the DH
    pitch frame's axes at zero pitch. The chain closes EXACTLY on the Si's DH frames: the pivot
    is derived, P1 = -(vertex 3 - vertex 2) in the pitch frame (the parallelogram's fourth vertex
    is the RCM), and the third bar turns by exactly pitch (the file's rounded angles are not
    used for it), so the insertion frame is the DH one for every pitch, to floating-point
    rounding. Each bar carries the fraction si_barK_mass / sum of pitch_link's mass and rotational
    inertia, its centre of mass where pitch_link's would be at zero pitch (the Classic bars' rule).
  -->
  <xacro:if value="${full and arm == 'si'}">
    <xacro:property name="p2" value="${inertials['pitch_link']}"/>
    <xacro:property name="si_mass_sum" value="${si_bar1_mass + si_bar2_mass + si_bar3_mass}"/>
    <!-- bar vectors in the pitch frame at zero pitch: the file's row frames have the pitch
         frame's axes turned by pi about z, hence the minus signs -->
    <xacro:property name="si_a" value="${[-si_bar1_length * cos(si_bar1_theta), -si_bar1_length * sin(si_bar1_theta), 0.0]}"/>
    <xacro:property name="si_b" value="${[-si_bar2_length * cos(si_bar1_theta + si_bar2_theta), -si_bar2_length * sin(si_bar1_theta + si_bar2_theta), 0.0]}"/>
    <!-- bar origins in the pitch frame at zero pitch: P1 = -b, vertex 2 = P1 + a, vertex 3 = a -->
    <xacro:property name="o1" value="${[-si_b[0], -si_b[1], 0.0]}"/>
    <xacro:property name="o2" value="${[si_a[0] - si_b[0], si_a[1] - si_b[1], 0.0]}"/>
    <xacro:property name="o3" value="${si_a}"/>

    <!-- the actuated pitch joint turns the first bar about P1 (in yaw_link: R_p (x, y, z) = (y, z, x)) -->
    <xacro:revolute name="pitch" parent="yaw_link" child="pitch1_bar_link"
                    xyz="${o1[1]} ${o1[2]} ${o1[0]}" rpy="${-pi/2} ${-pi/2} 0"
                    lower="${pitch_lower}" upper="${pitch_upper}"/>
    <link name="${prefix}pitch1_bar_link">
      <xacro:inertial_from entry="${p2}" scale="${si_bar1_mass / si_mass_sum}"
                           dx="${-o1[0]}" dy="${-o1[1]}" dz="${-o1[2]}"/>
      <xacro:rod x0="0" y0="0" z0="0" x1="${si_a[0]}" y1="${si_a[1]}" z1="0" r="0.014" colour="back_orange"/>
    </link>

    <xacro:pgm_joint name="pitch2_bar" parent="pitch1_bar_link" child="pitch2_bar_link"
                     xyz="${si_a[0]} ${si_a[1]} 0" multiplier="-1"/>
    <link name="${prefix}pitch2_bar_link">
      <xacro:inertial_from entry="${p2}" scale="${si_bar2_mass / si_mass_sum}"
                           dx="${-o2[0]}" dy="${-o2[1]}" dz="${-o2[2]}"/>
      <xacro:rod x0="0" y0="0" z0="0" x1="${si_b[0]}" y1="${si_b[1]}" z1="0" r="0.012" colour="bottom_green"/>
    </link>

    <xacro:pgm_joint name="pitch3_bar" parent="pitch2_bar_link" child="pitch3_bar_link"
                     xyz="${si_b[0]} ${si_b[1]} 0" multiplier="1"/>
    <link name="${prefix}pitch3_bar_link">
      <xacro:inertial_from entry="${p2}" scale="${si_bar3_mass / si_mass_sum}"
                           dx="${-o3[0]}" dy="${-o3[1]}" dz="${-o3[2]}"/>
      <!-- the third bar runs from vertex 3 to the instrument's insertion stage -->
      <xacro:rod x0="0" y0="0" z0="0" x1="${-o3[0]}" y1="${L_rcc - o3[1]}" z1="0" r="0.010" colour="carrier_purple"/>
    </link>
    <xacro:property name="insertion_parent" value="pitch3_bar_link"/>
    <!-- the DH insertion origin (0, L_rcc, 0) in the pitch frame, seen from vertex 3 -->
    <xacro:property name="insertion_xyz" value="${-o3[0]} ${L_rcc - o3[1]} 0"/>
  </xacro:if>

  <!-- ===================== insertion and instrument ===================== -->
  <joint name="${prefix}insertion" type="prismatic">
    <parent link="${prefix}${insertion_parent}"/>
    <child link="${prefix}insertion_link"/>
    <origin xyz="${insertion_xyz}" rpy="${pi/2} 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="${insertion_lower}" upper="${insertion_upper}" effort="${effort_limit}" velocity="${velocity_limit}"/>
    <xacro:joint_dynamics name="insertion"/>
  </joint>
  <link name="${prefix}insertion_link">
    <xacro:inertial_from entry="${inertials['insertion_link']}"/>
    <!-- the instrument's housing on the sterile adaptor, at the instrument base -->
    <xacro:block xyz="0 0 0.045" size="0.05 0.07 0.09" colour="housing_white"/>
  </link>

  <!--
    The instrument: one joint per DH row of instruments.yaml (roll, then the wrist), each
    Rx(alpha) Tx(a) Rz(q + theta_offset) Tz(d) = [joint origin] Rz(q): the origin is
    xyz = (a, -sin(alpha) d, cos(alpha) d) and the rotation Rx(alpha) Rz(theta_offset). Rows with
    "mimic" (the snake-like wrists' second pitch and yaw rows) follow their joint with
    multiplier 1. Links are named after their joint (roll_link, wrist_pitch_link, ...); the
    jaw turns about the last DH frame's z.
  -->

  <!-- <origin> of a rotation matrix R (nested lists, rows) and a translation: URDF rpy is
       R = Rz(yaw) Ry(pitch) Rx(roll); at pitch = +-pi/2 only yaw - +roll is defined, roll := 0;
       "+ 0.0" writes a signed zero as 0.0 -->
  <xacro:macro name="origin_of" params="R x y z">
    <xacro:property name="s31" value="${python.max(-1.0, python.min(1.0, R[2][0]))}"/>
    <xacro:if value="${fabs(s31) &lt; 1.0 - 1e-12}">
      <origin xyz="${x + 0.0} ${y + 0.0} ${z + 0.0}"
              rpy="${atan2(R[2][1], R[2][2]) + 0.0} ${-asin(s31) + 0.0} ${atan2(R[1][0], R[0][0]) + 0.0}"/>
    </xacro:if>
    <xacro:unless value="${fabs(s31) &lt; 1.0 - 1e-12}">
      <origin xyz="${x + 0.0} ${y + 0.0} ${z + 0.0}" rpy="0 ${-asin(s31) + 0.0} ${atan2(-R[0][1], R[1][1]) + 0.0}"/>
    </xacro:unless>
  </xacro:macro>

  <!-- the rows, one per level of recursion; parent: the link the first row's joint hangs on -->
  <xacro:macro name="instrument_rows" params="rows parent">
    <xacro:if value="${python.len(rows) > 0}">
      <xacro:property name="row" value="${rows[0]}"/>
      <xacro:property name="ca" value="${cos(row['alpha'])}"/>
      <xacro:property name="sa" value="${sin(row['alpha'])}"/>
      <xacro:property name="ct" value="${cos(row['theta_offset'])}"/>
      <xacro:property name="st" value="${sin(row['theta_offset'])}"/>
      <xacro:property name="child" value="${row['joint']}_link"/>
      <joint name="${prefix}${row['joint']}" type="revolute">
        <parent link="${prefix}${parent}"/>
        <child link="${prefix}${child}"/>
        <xacro:origin_of R="${[[ct, -st, 0.0], [ca * st, ca * ct, -sa], [sa * st, sa * ct, ca]]}"
                         x="${row['a']}" y="${-sa * row['d']}" z="${ca * row['d']}"/>
        <axis xyz="0 0 1"/>
        <limit lower="${row['limits'][0]}" upper="${row['limits'][1]}" effort="${effort_limit}" velocity="${velocity_limit}"/>
        <xacro:if value="${'mimic' in row}">
          <mimic joint="${prefix}${row['mimic']}" multiplier="1" offset="0"/>
        </xacro:if>
        <xacro:unless value="${'mimic' in row}">
          <xacro:joint_dynamics name="${row['joint']}"/>
        </xacro:unless>
      </joint>
      <link name="${prefix}${child}">
        <xacro:if value="${child in inertials}">
          <xacro:inertial_from entry="${inertials[child]}"/>
        </xacro:if>
        <xacro:unless value="${child in inertials}">
          <!-- a snake wrist's second pitch or yaw link: nominal (psm_dimensions.xacro) -->
          <inertial>
            <origin xyz="0 0 0" rpy="0 0 0"/>
            <mass value="${snake_link_mass}"/>
            <inertia ixx="${snake_link_inertia}" ixy="0" ixz="0" iyy="${snake_link_inertia}" iyz="0"
                     izz="${snake_link_inertia}"/>
          </inertial>
        </xacro:unless>
        <xacro:if value="${row['joint'] == 'roll'}">
          <!-- the instrument shaft, from the housing down to the wrist -->
          <xacro:rod x0="0" y0="0" z0="${-row['d']}" x1="0" y1="0" z1="-0.003" r="${shaft_radius}" colour="shaft_black"/>
          <xacro:block xyz="0.0 0.0 ${-row['d'] + 0.004}" size="0.012 0.012 0.008" colour="shaft_black"/>
        </xacro:if>
        <xacro:unless value="${row['joint'] == 'roll'}">
          <xacro:rod x0="0" y0="0" z0="-0.0025" x1="0" y1="0" z1="0.0025" r="${python.min(0.003, shaft_radius)}" colour="wrist_silver"/>
        </xacro:unless>
        <!-- a link to the next row's origin -->
        <xacro:if value="${python.len(rows) > 1}">
          <xacro:property name="next" value="${rows[1]}"/>
          <xacro:property name="nx" value="${next['a']}"/>
          <xacro:property name="ny" value="${-sin(next['alpha']) * next['d']}"/>
          <xacro:property name="nz" value="${cos(next['alpha']) * next['d']}"/>
          <xacro:if value="${nx * nx + ny * ny + nz * nz > 1e-8 and row['joint'] != 'roll'}">
            <xacro:rod x0="0" y0="0" z0="0" x1="${nx}" y1="${ny}" z1="${nz}" r="0.0015" colour="wrist_silver"/>
          </xacro:if>
        </xacro:if>
        <xacro:if value="${python.len(rows) == 1}">
          <!-- the fixed half of the jaw, along y from the last DH origin to the tip -->
          <xacro:block xyz="-0.0012 ${tip_y / 2 + copysign(0.001, tip_y)} 0" size="0.0016 ${fabs(tip_y)} 0.003"
                       colour="wrist_gold"/>
        </xacro:if>
      </link>
      <xacro:instrument_rows rows="${rows[1:]}" parent="${child}"/>
    </xacro:if>
  </xacro:macro>

  <!-- the control point (measured_cp) in the last DH frame, and the tip L_yaw2tip beyond it
       (on the last frame's y axis for every catalogued tool: the jaw visuals lie along it) -->
  <xacro:property name="cp" value="${instrument['tooltip_offset']}"/>
  <xacro:property name="tip_y" value="${cp[1][3] + L_yaw2tip * cp[1][2]}"/>
  <xacro:property name="rows" value="${instrument['rows']}"/>
  <xacro:instrument_rows rows="${rows}" parent="insertion_link"/>
  <xacro:property name="last_link" value="${rows[python.len(rows) - 1]['joint']}_link"/>

  <!-- the jaw: one body turning about the last DH frame's z (the report's link 7) -->
  <xacro:revolute name="jaw" parent="${last_link}" child="jaw_link" xyz="0 0 0"
                  rpy="0 0 0" lower="${instrument['jaw_limits'][0]}" upper="${instrument['jaw_limits'][1]}"/>
  <link name="${prefix}jaw_link">
    <xacro:inertial_from entry="${inertials['jaw_link']}"/>
    <xacro:block xyz="0.0012 ${tip_y / 2 + copysign(0.001, tip_y)} 0" size="0.0016 ${fabs(tip_y)} 0.003"
                 colour="jaw_pink"/>
  </link>

  <joint name="${prefix}tool_cp" type="fixed">
    <parent link="${prefix}${last_link}"/>
    <child link="${prefix}tool_cp_link"/>
    <xacro:origin_of R="${cp}" x="${cp[0][3]}" y="${cp[1][3]}" z="${cp[2][3]}"/>
  </joint>
  <link name="${prefix}tool_cp_link"/>

  <joint name="${prefix}tool_tip" type="fixed">
    <parent link="${prefix}tool_cp_link"/>
    <child link="${prefix}tool_tip_link"/>
    <origin xyz="0 0 ${L_yaw2tip}" rpy="0 0 0"/>
  </joint>
  <link name="${prefix}tool_tip_link"/>
</robot>
