<?xml version="1.0"?>
<!--
  Every arm dimension of the Classic and Si PSM used by psm.urdf.xacro, in one place (SI units: m, rad).

  Sources (figures only; see docs/model.md):
    [DH]   dVRK modified-DH table: jhu-dvrk/sawIntuitiveResearchKit share/kinematic/PSM.json
           (lengths as in the RBE501 report, 3.1.3). The instruments' rows, limits and control
           points: instruments.yaml (every share/tool/*.json).
    [LIM]  dVRK controller joint limits (sawIntuitiveResearchKit), Classic PSM.
    [SI]   PSM Si arm: sawIntuitiveResearchKit share/kinematic/PSM_Si.json (same modified-DH
           structure as the Classic, insertion offset -0.4826, its own limits).
    [PGM]  parallelogram pivots: jhu-dvrk/dvrk_model urdf/Classic/PSM_base.urdf.xacro.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- [DH] arm lengths per arm (the instrument's rows come from instruments.yaml) -->
  <xacro:property name="L_rcc_classic" value="0.4318"/>  <!-- Classic: RCM to instrument base at zero insertion (insertion d offset) -->
  <xacro:property name="L_rcc_si" value="0.4826"/>       <!-- [SI] Si arm: insertion d offset -0.4826 -->
  <xacro:property name="L_yaw2tip" value="0.0102"/>      <!-- tool_cp_link to tool_tip_link, along z (the report's L_yaw2CtrlPnt) -->

  <!-- [LIM] arm joint limits (rad; insertion in m); the instrument's come from instruments.yaml -->
  <xacro:property name="yaw_limit_classic" value="1.588"/>
  <xacro:property name="pitch_lower_classic" value="-0.925025"/>
  <xacro:property name="pitch_upper_classic" value="0.925025"/>
  <xacro:property name="insertion_upper_classic" value="0.240"/>
  <xacro:property name="yaw_limit_si" value="2.964"/>          <!-- [SI] -->
  <xacro:property name="pitch_lower_si" value="-1.265"/>       <!-- [SI] -->
  <xacro:property name="pitch_upper_si" value="1.301"/>        <!-- [SI] -->
  <xacro:property name="insertion_upper_si" value="0.29"/>     <!-- [SI] -->
  <xacro:property name="insertion_lower" value="0.0"/>
  <!-- the snake wrists' second yaw and pitch links (wrist_yaw2_link, wrist_pitch2_link, not in the
       parameter sets): no public figure. A nominal 1 g body, a 1 mm sphere at the link origin
       (I = 2/5 m r^2), so that every moving link has an inertial (MuJoCo needs one). -->
  <xacro:property name="snake_link_mass" value="0.001"/>
  <xacro:property name="snake_link_inertia" value="4.0e-10"/>
  <!-- effort and velocity: NOT the hardware's. No public source gives them per joint; these are
       the placeholders the official dvrk_model URDF declares on every joint (effort="1000"
       velocity=".4"). Nothing in psm-model enforces them. -->
  <xacro:property name="effort_limit" value="1000"/>
  <xacro:property name="velocity_limit" value="0.4"/>

  <!--
    [PGM] parallelogram. Frames: yaw_link is the dVRK DH frame 1 (at the RCM). A is the back
    bar's pivot (the pitch axis) in yaw_link; B and T the bottom and top bar pivots on the back
    bar, in back_bar_link; F the front bar's pivot in yaw_link. The carrier pivot C on the bottom
    bar is not the official 0.520 / 0.0155 but is derived so that the loop closes exactly through
    the RCM (C = -R_p^T A, R_p the rotation of the pitch frame in yaw_link): the carrier then moves
    exactly like the dVRK DH frame 2 offset by B, and the tip FK equals the DH table to rounding.
  -->
  <xacro:property name="pgm_A_x" value="0.0"/>
  <xacro:property name="pgm_A_y" value="0.0295"/>
  <xacro:property name="pgm_A_z" value="0.5185"/>
  <xacro:property name="pgm_F_z" value="0.4285"/>
  <xacro:property name="pgm_B_x" value="0.04178"/>
  <xacro:property name="pgm_B_y" value="0.15007"/>
  <xacro:property name="pgm_B_z" value="-0.0137"/>
  <xacro:property name="pgm_T_x" value="0.04209"/>
  <xacro:property name="pgm_T_y" value="0.18695"/>
  <xacro:property name="pgm_T_z" value="-0.02412"/>
  <!-- R_p^T (x, y, z) = (z, x, y): the pitch frame's axes seen from yaw_link -->
  <xacro:property name="pgm_C_x" value="${-pgm_A_z}"/>
  <xacro:property name="pgm_C_y" value="${-pgm_A_x}"/>
  <xacro:property name="pgm_C_z" value="${-pgm_A_y}"/>

  <!--
    Bar lengths (m) used for the visuals and as the weights of the link-2 mass split in the full
    model: each of the five parallelogram bodies gets the fraction L_k / sum(L) of link 2's mass
    and rotational inertia, about link 2's centre of mass (see docs/model.md).
  -->
  <xacro:property name="len_back_bar" value="0.19"/>
  <xacro:property name="len_front_bar" value="0.19"/>
  <xacro:property name="len_bottom_bar" value="0.52"/>
  <xacro:property name="len_top_bar" value="0.52"/>
  <xacro:property name="len_carrier" value="0.43"/>

  <!--
    [SIGC] the PSM Si's parallelogram, from its gravity model: sawIntuitiveResearchKit
    share/kinematic/PSM_Si_physical.json (modified-DH rows pitch1, pitch2, pitch3 driven by
    +q2, -q2, +q2). In the row frames, with the pitch1 pivot at the origin and q = 0, the
    vertices are 1 (0, 0), 2 = 1 + si_bar1_length (cos t1, sin t1) and
    3 = 2 + si_bar2_length (cos (t1 + t2), sin (t1 + t2)), t1 = si_bar1_theta,
    t2 = si_bar2_theta. The file's other figures are not used: its pivot offset
    (A = -0.0712, 0.2913) does not put the insertion axis through the RCM (it misses it by
    0.630 m along the yaw axis, a shift gravity does not see), and its third angle 0.207187
    (the three sum to -3e-6 rad, not 0) would tilt the insertion axis; psm.urdf.xacro derives
    the pivot from the closure instead (docs/model.md).
    The bar masses (kg) give the fixed fractions of pitch_link's mass each bar carries.
  -->
  <xacro:property name="si_bar1_theta" value="-2.04193"/>
  <xacro:property name="si_bar1_length" value="0.203130"/>
  <xacro:property name="si_bar2_theta" value="1.83474"/>
  <xacro:property name="si_bar2_length" value="0.346122"/>
  <xacro:property name="si_bar1_mass" value="1.005"/>
  <xacro:property name="si_bar2_mass" value="2.060"/>
  <xacro:property name="si_bar3_mass" value="2.041"/>

  <!-- visual sizes (m): presentation only -->
  <xacro:property name="shaft_radius" value="0.0042"/>
  <xacro:property name="bar_width" value="0.03"/>
</robot>
