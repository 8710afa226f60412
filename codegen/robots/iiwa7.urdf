<?xml version="1.0"?>
<!--
  KUKA LBR iiwa 7 R800 with a hitting block on the flange, for the hitflux generator.

  Written for hitflux from the public figures of lbr-stack/lbr_fri_ros2_stack
  (lbr_description/urdf/iiwa7/iiwa7_description.xacro and joint_limits.yaml,
  commit 218d723f, Apache-2.0): joint origins and axes, link inertials (KUKA CAD
  via fusion2urdf, scaled to the 23.9 kg datasheet mass; centre of mass and
  inertia about it), position limits (+-170, 120, 170, 120, 170, 120, 175 deg) and
  velocity limits (98, 98, 100, 130, 140, 180, 180 deg/s), both converted to rad
  and rad/s. Effort limits are the KUKA datasheet torques (176, 176, 110, 110,
  110, 40, 40 N m); the source file only has a placeholder of 200. Visuals,
  collisions, damping and friction are left out.

  Hitting tool (hitflux): iiwa7_hitting_block is an aluminium block of
  0.06 x 0.06 x 0.05 m (x, y, z) bolted to the flange iiwa7_link_ee (0.035 m
  along link-7 z from iiwa7_link_7), mass 0.3 kg (as specified for the hitflux
  block; solid aluminium of that size would be 0.49 kg), centre of mass at its
  centre 0.025 m above the flange, inertia of a uniform cuboid of that mass:
  ixx = m (b^2 + c^2) / 12, iyy = m (a^2 + c^2) / 12, izz = m (a^2 + b^2) / 12.
  iiwa7_tool is a frame (no mass) at the block centre: the hitting end-effector
  point, 0.06 m along link-7 z from iiwa7_link_7.
-->
<robot name="iiwa7">
  <link name="iiwa7_link_0">
    <inertial>
      <origin xyz="-0.012857 0.0 0.069964" rpy="0 0 0"/>
      <mass value="4.855658"/>
      <inertia ixx="0.017839" ixy="0.0" ixz="0.000781" iyy="0.022294" iyz="0.0" izz="0.021334"/>
    </inertial>
  </link>
  <joint name="iiwa7_A1" type="revolute">
    <parent link="iiwa7_link_0"/>
    <child link="iiwa7_link_1"/>
    <origin xyz="0.0 0.0 0.1475" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.7104226669544429" effort="176"/>
  </joint>
  <link name="iiwa7_link_1">
    <inertial>
      <origin xyz="0.0 -0.034819 0.123299" rpy="0 0 0"/>
      <mass value="3.394011"/>
      <inertia ixx="0.021383" ixy="0.0" ixz="0.0" iyy="0.020403" iyz="0.003797" izz="0.007563"/>
    </inertial>
  </link>
  <joint name="iiwa7_A2" type="revolute">
    <parent link="iiwa7_link_1"/>
    <child link="iiwa7_link_2"/>
    <origin xyz="0.0 -0.0105 0.1925" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="1.7104226669544429" effort="176"/>
  </joint>
  <link name="iiwa7_link_2">
    <inertial>
      <origin xyz="0.0 0.039793 0.086944" rpy="0 0 0"/>
      <mass value="4.031991"/>
      <inertia ixx="0.031697" ixy="0.0" ixz="0.0" iyy="0.03008" iyz="0.005889" izz="0.009666"/>
    </inertial>
  </link>
  <joint name="iiwa7_A3" type="revolute">
    <parent link="iiwa7_link_2"/>
    <child link="iiwa7_link_3"/>
    <origin xyz="0.0 0.0105 0.2075" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="1.7453292519943295" effort="110"/>
  </joint>
  <link name="iiwa7_link_3">
    <inertial>
      <origin xyz="0.0 0.034819 0.123299" rpy="0 0 0"/>
      <mass value="3.394011"/>
      <inertia ixx="0.021383" ixy="0.0" ixz="0.0" iyy="0.020403" iyz="-0.003797" izz="0.007563"/>
    </inertial>
  </link>
  <joint name="iiwa7_A4" type="revolute">
    <parent link="iiwa7_link_3"/>
    <child link="iiwa7_link_4"/>
    <origin xyz="0.0 0.0105 0.1925" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="2.2689280275926285" effort="110"/>
  </joint>
  <link name="iiwa7_link_4">
    <inertial>
      <origin xyz="0.0 -0.039793 0.086944" rpy="0 0 0"/>
      <mass value="4.031989"/>
      <inertia ixx="0.031695" ixy="0.0" ixz="0.0" iyy="0.030079" iyz="-0.005889" izz="0.009665"/>
    </inertial>
  </link>
  <joint name="iiwa7_A5" type="revolute">
    <parent link="iiwa7_link_4"/>
    <child link="iiwa7_link_5"/>
    <origin xyz="0.0 -0.0105 0.2075" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" velocity="2.4434609527920612" effort="110"/>
  </joint>
  <link name="iiwa7_link_5">
    <inertial>
      <origin xyz="0.0 -0.029824 0.076267" rpy="0 0 0"/>
      <mass value="1.529239"/>
      <inertia ixx="0.008485" ixy="0.0" ixz="0.0" iyy="0.007136" iyz="0.002806" izz="0.003848"/>
    </inertial>
  </link>
  <joint name="iiwa7_A6" type="revolute">
    <parent link="iiwa7_link_5"/>
    <child link="iiwa7_link_6"/>
    <origin xyz="0.0 -0.0707 0.1925" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" velocity="3.1415926535897931" effort="40"/>
  </joint>
  <link name="iiwa7_link_6">
    <inertial>
      <origin xyz="0.0 0.07102 0.00495" rpy="0 0 0"/>
      <mass value="2.403626"/>
      <inertia ixx="0.007067" ixy="0.0" ixz="0.0" iyy="0.006804" iyz="0.000311" izz="0.004629"/>
    </inertial>
  </link>
  <joint name="iiwa7_A7" type="revolute">
    <parent link="iiwa7_link_6"/>
    <child link="iiwa7_link_7"/>
    <origin xyz="0.0 0.0707 0.091" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900763" upper="3.0543261909900763" velocity="3.1415926535897931" effort="40"/>
  </joint>
  <link name="iiwa7_link_7">
    <inertial>
      <origin xyz="0.000003 -0.000002 0.013782" rpy="0 0 0"/>
      <mass value="0.259474"/>
      <inertia ixx="0.000171" ixy="0.0" ixz="0.0" iyy="0.000171" iyz="0.0" izz="0.000299"/>
    </inertial>
  </link>
  <joint name="iiwa7_joint_ee" type="fixed">
    <parent link="iiwa7_link_7"/>
    <child link="iiwa7_link_ee"/>
    <origin xyz="0 0 0.035" rpy="0 0 0"/>
  </joint>
  <link name="iiwa7_link_ee"/>
  <joint name="iiwa7_joint_hitting_block" type="fixed">
    <parent link="iiwa7_link_ee"/>
    <child link="iiwa7_hitting_block"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="iiwa7_hitting_block">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0001525" ixy="0" ixz="0" iyy="0.0001525" iyz="0" izz="0.00018"/>
    </inertial>
  </link>
  <joint name="iiwa7_joint_tool" type="fixed">
    <parent link="iiwa7_hitting_block"/>
    <child link="iiwa7_tool"/>
    <origin xyz="0 0 0.025" rpy="0 0 0"/>
  </joint>
  <link name="iiwa7_tool"/>
</robot>
