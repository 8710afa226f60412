<?xml version="1.0"?>
<!--
  A 2-joint chain (base -> tool_link) whose fixed joints and lumped inertials
  can be checked by hand; test_urdf_chain.cpp does so. All angles are exact
  multiples of 90 deg so that every rotation is a signed permutation.

  - base and base_plate (fixed to base before joint j1) carry mass that must
    be dropped; side_joint is a movable branch off the base and is ignored.
  - j1 (about z) moves l1; l1_mid is fixed to l1 and lumped into it.
  - j2 (about y) moves l2; tool_link (the tip, no inertial) and payload
    (fixed below the tip) are fixed to l2; payload is lumped into l2.
  - rpy appears on joint origins (j1, f1, j2) and inertial origins (l1, l2).
-->
<robot name="good_lumping">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>

  <joint name="base_plate_mount" type="fixed">
    <parent link="base"/>
    <child link="base_plate"/>
    <origin xyz="0 0 0.05" rpy="0 0 0"/>
  </joint>
  <link name="base_plate">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.0015"/>
    </inertial>
  </link>

  <joint name="side_joint" type="revolute">
    <parent link="base"/>
    <child link="side_link"/>
    <origin xyz="0.2 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/>
  </joint>
  <link name="side_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>

  <joint name="j1" type="revolute">
    <parent link="base_plate"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="10"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0.2" rpy="1.5707963267948966 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0.002" ixz="0" iyy="0.02" iyz="0" izz="0.025"/>
    </inertial>
  </link>

  <joint name="f1" type="fixed">
    <parent link="l1"/>
    <child link="l1_mid"/>
    <origin xyz="0.3 0 0.2" rpy="0 0 1.5707963267948966"/>
  </joint>
  <link name="l1_mid">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.0015" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.003"/>
    </inertial>
  </link>

  <joint name="j2" type="revolute">
    <parent link="l1_mid"/>
    <child link="l2"/>
    <origin xyz="0.1 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="3" effort="5"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 1.5707963267948966 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.006"/>
    </inertial>
  </link>

  <joint name="f2" type="fixed">
    <parent link="l2"/>
    <child link="tool_link"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
  </joint>
  <link name="tool_link"/>

  <joint name="f3" type="fixed">
    <parent link="tool_link"/>
    <child link="payload"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
  </joint>
  <link name="payload">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
</robot>
