<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 14 R820 as simulated in PyBullet by the hitting-flux paper
  (epfl-lasa/hitting_sim loads pybullet_data kuka_iiwa/model.urdf), for the
  hitflux generator.

  Written for hitflux from the figures of bulletphysics/bullet3
  data/kuka_iiwa/model.urdf (commit 6c888f4a; that file: Copyright (c) 2015,
  Robert Krug & Todor Stoyanov, AASS Research Center, Orebro University,
  BSD-2-Clause-style licence): joint origins with their rpy (rounded pi/2 and pi
  kept as in the file), axes, position limits and the placeholder inertials
  (4, 4, 3, 2.7, 1.7, 1.8, 0.3 kg, diagonal). The base link keeps the file's
  inertial with mass 0 (PyBullet's fixed base); the generator drops it. Names
  are iiwa14_ instead of lbr_iiwa_.

  Velocity limits (1.48, 1.48, 1.74, 1.30, 2.26, 2.35, 2.35 rad/s) are the
  iiwa 14 values used by hitting_sim; effort limits (320, 320, 176, 176, 110,
  40, 40 N m) are the KUKA iiwa 14 datasheet torques. The file itself has 10
  rad/s and 300 N m placeholders. Visuals, collisions and damping are left out.

  Tool point: the centre of mass of link 7, 0.02 m along link-7 z from
  iiwa14_link_7 (what hitting_sim reads as the end-effector position), given
  as tool_xyz in iiwa14_pybullet.codegen. There is no flange frame here.
-->
<robot name="iiwa14_pybullet">
  <link name="iiwa14_link_0">
    <inertial>
      <origin xyz="-0.1 0 0.07" rpy="0 0 0"/>
      <mass value="0.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <joint name="iiwa14_joint_1" type="revolute">
    <parent link="iiwa14_link_0"/>
    <child link="iiwa14_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" velocity="1.48" effort="320"/>
  </joint>
  <link name="iiwa14_link_1">
    <inertial>
      <origin xyz="0 -0.03 0.12" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="iiwa14_joint_2" type="revolute">
    <parent link="iiwa14_link_1"/>
    <child link="iiwa14_link_2"/>
    <origin xyz="0 0 0.2025" rpy="1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" velocity="1.48" effort="320"/>
  </joint>
  <link name="iiwa14_link_2">
    <inertial>
      <origin xyz="0.0003 0.059 0.042" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.044"/>
    </inertial>
  </link>
  <joint name="iiwa14_joint_3" type="revolute">
    <parent link="iiwa14_link_2"/>
    <child link="iiwa14_link_3"/>
    <origin xyz="0 0.2045 0" rpy="1.57079632679 0 3.14159265359"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" velocity="1.74" effort="176"/>
  </joint>
  <link name="iiwa14_link_3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="iiwa14_joint_4" type="revolute">
    <parent link="iiwa14_link_3"/>
    <child link="iiwa14_link_4"/>
    <origin xyz="0 0 0.2155" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" velocity="1.30" effort="176"/>
  </joint>
  <link name="iiwa14_link_4">
    <inertial>
      <origin xyz="0 0.067 0.034" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.029"/>
    </inertial>
  </link>
  <joint name="iiwa14_joint_5" type="revolute">
    <parent link="iiwa14_link_4"/>
    <child link="iiwa14_link_5"/>
    <origin xyz="0 0.1845 0" rpy="-1.57079632679 3.14159265359 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96705972839" upper="2.96705972839" velocity="2.26" effort="110"/>
  </joint>
  <link name="iiwa14_link_5">
    <inertial>
      <origin xyz="0.0001 0.021 0.076" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.005"/>
    </inertial>
  </link>
  <joint name="iiwa14_joint_6" type="revolute">
    <parent link="iiwa14_link_5"/>
    <child link="iiwa14_link_6"/>
    <origin xyz="0 0 0.2155" rpy="1.57079632679 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.09439510239" upper="2.09439510239" velocity="2.35" effort="40"/>
  </joint>
  <link name="iiwa14_link_6">
    <inertial>
      <origin xyz="0 0.0006 0.0004" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0047"/>
    </inertial>
  </link>
  <joint name="iiwa14_joint_7" type="revolute">
    <parent link="iiwa14_link_6"/>
    <child link="iiwa14_link_7"/>
    <origin xyz="0 0.081 0" rpy="-1.57079632679 3.14159265359 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.05432619099" upper="3.05432619099" velocity="2.35" effort="40"/>
  </joint>
  <link name="iiwa14_link_7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
</robot>
