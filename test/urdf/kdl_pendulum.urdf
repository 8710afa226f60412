<?xml version="1.0"?>
<!-- Planar double pendulum hanging along -z, both joints about +y, with a fixed tool link
     carrying a small point mass and a sensor fixed to the upper arm off the base-to-tip path.
     Used by test/test_kdl_reference.cpp, which repeats every number below in its closed-form
     model: change both together.
     Units: m, rad, kg, kg m^2. -->
<robot name="kdl_pendulum">
  <link name="base"/>

  <joint name="shoulder" type="revolute">
    <parent link="base"/>
    <child link="upper_arm"/>
    <origin xyz="0.1 0 1.0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="50" velocity="5"/>
  </joint>

  <link name="upper_arm">
    <inertial>
      <!-- Rotated inertial frame: the link-frame Iyy differs from iyy below. -->
      <origin xyz="0 0 -0.3" rpy="0.3 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.004" ixy="0.0002" ixz="-0.0003" iyy="0.003" iyz="0.0001" izz="0.002"/>
    </inertial>
  </link>

  <joint name="sensor_mount" type="fixed">
    <parent link="upper_arm"/>
    <child link="sensor"/>
    <origin xyz="0.05 0.03 -0.2" rpy="0 0 0.3"/>
  </joint>

  <link name="sensor">
    <inertial>
      <origin xyz="0.01 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="3e-4"/>
    </inertial>
  </link>

  <joint name="elbow" type="continuous">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0 0 -0.6" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
  </joint>

  <link name="forearm">
    <inertial>
      <origin xyz="0 0 -0.25" rpy="0 0 0.5"/>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0.0001" iyy="0.0025" iyz="0" izz="0.001"/>
    </inertial>
  </link>

  <joint name="tool_mount" type="fixed">
    <parent link="forearm"/>
    <child link="tool_link"/>
    <origin xyz="0 0 -0.5" rpy="0 0 0.4"/>
  </joint>

  <link name="tool_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.2"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
</robot>
