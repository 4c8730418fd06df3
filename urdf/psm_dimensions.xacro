<?xml version="1.0"?>
<!--
  Every dimension of the Classic PSM used by psm.urdf.xacro, in one place (SI units: m, rad).

  Sources (figures only; see docs/model.md):
    [DH]   dVRK modified-DH table: jhu-dvrk/sawIntuitiveResearchKit share/kinematic/PSM.json and
           share/tool/LARGE_NEEDLE_DRIVER_400006.json (lengths as in the RBE501 report, 3.1.3).
    [LIM]  dVRK controller joint limits (sawIntuitiveResearchKit), Classic PSM and LND 400006.
    [PGM]  parallelogram pivots: jhu-dvrk/dvrk_model urdf/Classic/PSM_base.urdf.xacro.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <!-- [DH] lengths -->
  <xacro:property name="L_rcc" value="0.4318"/>          <!-- RCM to instrument base at zero insertion -->
  <xacro:property name="L_tool_400006" value="0.4162"/>  <!-- LND 400006 shaft: instrument base to wrist pitch axis -->
  <xacro:property name="L_tool_420006" value="0.4826"/>  <!-- LND Si 420006 -->
  <xacro:property name="L_pitch2yaw" value="0.0091"/>    <!-- wrist pitch axis to wrist yaw axis -->
  <xacro:property name="L_yaw2tip" value="0.0102"/>      <!-- wrist yaw axis to the tool tip (control point) -->

  <!-- [LIM] joint limits (rad; insertion in m) -->
  <xacro:property name="yaw_limit" value="1.588"/>
  <xacro:property name="pitch_limit" value="0.925025"/>
  <xacro:property name="insertion_lower" value="0.0"/>
  <xacro:property name="insertion_upper" value="0.240"/>
  <xacro:property name="roll_limit" value="4.53786"/>
  <xacro:property name="wrist_limit" value="1.39626"/>
  <xacro:property name="jaw_lower" value="-0.698132"/>
  <xacro:property name="jaw_upper" value="1.39626"/>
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

  <!-- visual sizes (m): presentation only -->
  <xacro:property name="shaft_radius" value="0.0042"/>
  <xacro:property name="bar_width" value="0.03"/>
</robot>
