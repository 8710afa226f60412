<?xml version="1.0"?>
<!--
  hoop7: a 7-DoF arm made up for the new_robot example (not a real robot). Its
  kinematics differ from the iiwa's: offsets of 0.075 m between joints 3-4 and
  4-5 and 0.085 m before joint 7, a 0.015 m step at joint 3, joint frames turned
  by rpy origins written to 9 digits as ROS descriptions print them
  (1.570796327), a 15-degree yaw in joint 7's origin, an elbow (joint 4) that
  bends one way only, and a wrist (joint 6) from -0.1 to 3.7 rad.
  Inertials: boxes of the link's mass about a shifted centre of mass, turned
  slightly about x in the inertial origin.
-->
<robot name="hoop7">
  <link name="hoop7_base"/>
  <joint name="hoop7_joint_1" type="revolute">
    <parent link="hoop7_base"/>
    <child link="hoop7_link_1"/>
    <origin xyz="0 0 0.31" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.3" effort="120"/>
  </joint>
  <link name="hoop7_link_1">
    <inertial>
      <origin xyz="0 -0.02 -0.09" rpy="0.05 0 0"/>
      <mass value="3.8"/>
      <inertia ixx="0.0172267" ixy="0" ixz="0" iyy="0.0172267" iyz="0" izz="0.00912"/>
    </inertial>
  </link>
  <joint name="hoop7_joint_2" type="revolute">
    <parent link="hoop7_link_1"/>
    <child link="hoop7_link_2"/>
    <origin xyz="0 0 0" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.9" upper="1.9" velocity="2.3" effort="120"/>
  </joint>
  <link name="hoop7_link_2">
    <inertial>
      <origin xyz="0 -0.15 0.02" rpy="0.05 0 0"/>
      <mass value="3.4"/>
      <inertia ixx="0.0289283" ixy="0" ixz="0" iyy="0.00685667" iyz="0" izz="0.0289283"/>
    </inertial>
  </link>
  <joint name="hoop7_joint_3" type="revolute">
    <parent link="hoop7_link_2"/>
    <child link="hoop7_link_3"/>
    <origin xyz="0 -0.34 0.015" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.4" effort="80"/>
  </joint>
  <link name="hoop7_link_3">
    <inertial>
      <origin xyz="0.03 0.02 -0.07" rpy="0.05 0 0"/>
      <mass value="2.9"/>
      <inertia ixx="0.0120833" ixy="0" ixz="0" iyy="0.0120833" iyz="0" izz="0.00483333"/>
    </inertial>
  </link>
  <joint name="hoop7_joint_4" type="revolute">
    <parent link="hoop7_link_3"/>
    <child link="hoop7_link_4"/>
    <origin xyz="0.075 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0" upper="-0.1" velocity="2.4" effort="80"/>
  </joint>
  <link name="hoop7_link_4">
    <inertial>
      <origin xyz="-0.035 0.09 0.01" rpy="0.05 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0126533" ixy="0" ixz="0" iyy="0.00433333" iyz="0" izz="0.0126533"/>
    </inertial>
  </link>
  <joint name="hoop7_joint_5" type="revolute">
    <parent link="hoop7_link_4"/>
    <child link="hoop7_link_5"/>
    <origin xyz="-0.075 0.37 0" rpy="-1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="2.8" effort="40"/>
  </joint>
  <link name="hoop7_link_5">
    <inertial>
      <origin xyz="0 0.03 -0.11" rpy="0.05 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00941667" ixy="0" ixz="0" iyy="0.00941667" iyz="0" izz="0.0027"/>
    </inertial>
  </link>
  <joint name="hoop7_joint_6" type="revolute">
    <parent link="hoop7_link_5"/>
    <child link="hoop7_link_6"/>
    <origin xyz="0 0 0.012" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="3.7" velocity="2.8" effort="40"/>
  </joint>
  <link name="hoop7_link_6">
    <inertial>
      <origin xyz="0.045 -0.01 0" rpy="0.05 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.0016" ixy="0" ixz="0" iyy="0.0018125" iyz="0" izz="0.0018125"/>
    </inertial>
  </link>
  <joint name="hoop7_joint_7" type="revolute">
    <parent link="hoop7_link_6"/>
    <child link="hoop7_link_7"/>
    <origin xyz="0.085 0 0" rpy="1.570796327 0 0.261799388"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9" upper="2.9" velocity="3.0" effort="12"/>
  </joint>
  <link name="hoop7_link_7">
    <inertial>
      <origin xyz="0 0 0.03" rpy="0.05 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.000495833" ixy="0" ixz="0" iyy="0.000495833" iyz="0" izz="0.000571667"/>
    </inertial>
  </link>
  <joint name="hoop7_flange_joint" type="fixed">
    <parent link="hoop7_link_7"/>
    <child link="hoop7_flange"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <link name="hoop7_flange"/>
</robot>
