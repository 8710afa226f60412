<?xml version="1.0"?>
<!--
  testarm6: a made-up 6-DoF serial arm for the hitflux generator (not a real
  robot). It exists to show that the generated code follows the URDF and to
  exercise the front end: rpy on joint and inertial origins, two fixed links
  between joints 2 and 3 (ta6_elbow_housing carries mass, ta6_slide_base does
  not), a prismatic joint 3 (0 to 0.3 m), a joint axis off the principal
  directions (joint 4, axis (0, 0.6, 0.8)), inertia tensors with off-diagonal
  terms, an off-chain fixed sensor box on link 3, a continuous last joint and a
  fixed flange frame after it. The tool point is about 1.0 m from the base at
  q = 0 (0.3 m more with the slide out); 13.35 kg without the base.

  Inertias: principal moments of cuboids and cylinders of the link's mass,
  turned by a small rotation (so the tensor has off-diagonal terms), rounded to
  6 significant digits. All are positive definite and satisfy the triangle
  inequality. The tool point (ta6_flange plus the offset in testarm6.codegen)
  is in front of the flange.
-->
<robot name="testarm6">
  <link name="ta6_base">
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.0114333" ixy="0" ixz="0" iyy="0.0114333" iyz="0" izz="0.0162"/>
    </inertial>
  </link>

  <joint name="ta6_joint_1" type="revolute">
    <parent link="ta6_base"/>
    <child link="ta6_link_1"/>
    <origin xyz="0 0 0.10" rpy="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8" upper="2.8" velocity="2.2" effort="140"/>
  </joint>
  <link name="ta6_link_1">
    <inertial>
      <origin xyz="0 0.01 0.08" rpy="0.05 0 0"/>
      <mass value="3.2"/>
      <inertia ixx="0.0125303" ixy="-4.48304e-05" ixz="0.000370603" iyy="0.0124924"
               iyz="0.000559184" izz="0.00793735"/>
    </inertial>
  </link>

  <!-- Shoulder pitch: the joint frame's z is link 1's y. -->
  <joint name="ta6_joint_2" type="revolute">
    <parent link="ta6_link_1"/>
    <child link="ta6_link_2"/>
    <origin xyz="0 0.06 0.16" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" velocity="2.0" effort="140"/>
  </joint>
  <link name="ta6_link_2">
    <inertial>
      <origin xyz="0.2 0 0.02" rpy="0 0 0.05"/>
      <mass value="4.1"/>
      <inertia ixx="0.0081866" ixy="-0.00507836" ixz="0.00250981" iyy="0.0582913"
               iyz="0.000251821" izz="0.0579571"/>
    </inertial>
  </link>

  <!-- Elbow: a fixed 0.5 rad bend, then the slide carriage rolled by 90 deg. -->
  <joint name="ta6_elbow_mount" type="fixed">
    <parent link="ta6_link_2"/>
    <child link="ta6_elbow_housing"/>
    <origin xyz="0.40 0 0" rpy="0 0 0.5"/>
  </joint>
  <link name="ta6_elbow_housing">
    <inertial>
      <origin xyz="0.03 0 0.01" rpy="0 0.1 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.00123761" ixy="5.03355e-05" ixz="-7.85618e-06" iyy="0.00156305"
               iyz="-5.19812e-05" izz="0.00181934"/>
    </inertial>
  </link>
  <joint name="ta6_slide_mount" type="fixed">
    <parent link="ta6_elbow_housing"/>
    <child link="ta6_slide_base"/>
    <origin xyz="0.06 0 0" rpy="1.5707963267948966 0 0"/>
  </joint>
  <link name="ta6_slide_base"/>

  <joint name="ta6_joint_3" type="prismatic">
    <parent link="ta6_slide_base"/>
    <child link="ta6_link_3"/>
    <origin xyz="0.05 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" velocity="0.5" effort="600"/>
  </joint>
  <link name="ta6_link_3">
    <inertial>
      <origin xyz="0.17 0 0" rpy="0.1 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.00185366" ixy="-0.00174739" ixz="0.00136315" iyy="0.021059"
               iyz="0.000123015" izz="0.0211207"/>
    </inertial>
  </link>

  <!-- Off-chain sensor box on the forearm, lumped into link 3. -->
  <joint name="ta6_sensor_mount" type="fixed">
    <parent link="ta6_link_3"/>
    <child link="ta6_sensor_box"/>
    <origin xyz="0.1 0 0.06" rpy="0 0 0.7"/>
  </joint>
  <link name="ta6_sensor_box">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0.2 0"/>
      <mass value="0.35"/>
      <inertia ixx="0.00012215" ixy="-1.14421e-05" ixz="1.40705e-05" iyy="0.000232421"
               iyz="-1.19577e-06" izz="0.000257929"/>
    </inertial>
  </link>

  <joint name="ta6_joint_4" type="revolute">
    <parent link="ta6_link_3"/>
    <child link="ta6_link_4"/>
    <origin xyz="0.35 0 0" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 0.6 0.8"/>
    <limit lower="-2.6" upper="2.6" velocity="2.8" effort="50"/>
  </joint>
  <link name="ta6_link_4">
    <inertial>
      <origin xyz="0 0.02 0.05" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.00316111" ixy="2.73949e-06" ixz="2.78589e-05" iyy="0.00314815"
               iyz="-0.000137432" izz="0.00176407"/>
    </inertial>
  </link>

  <joint name="ta6_joint_5" type="revolute">
    <parent link="ta6_link_4"/>
    <child link="ta6_link_5"/>
    <origin xyz="0 0 0.12" rpy="1.5707963267948966 0 0.5235987755982988"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.0" upper="2.0" velocity="3.0" effort="30"/>
  </joint>
  <link name="ta6_link_5">
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.00150741" ixy="3.00027e-06" ixz="-5.95242e-05" iyy="0.00151333"
               iyz="2.48821e-05" izz="0.00102093"/>
    </inertial>
  </link>

  <joint name="ta6_joint_6" type="continuous">
    <parent link="ta6_link_5"/>
    <child link="ta6_link_6"/>
    <origin xyz="0 0 0.09" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit velocity="4.0" effort="15"/>
  </joint>
  <link name="ta6_link_6">
    <inertial>
      <origin xyz="0 0 0.015" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00019" ixy="0" ixz="0" iyy="0.000192903" iyz="-1.92088e-05"
               izz="0.000317097"/>
    </inertial>
  </link>

  <joint name="ta6_flange_mount" type="fixed">
    <parent link="ta6_link_6"/>
    <child link="ta6_flange"/>
    <origin xyz="0 0 0.03" rpy="0 0 0.7853981633974483"/>
  </joint>
  <link name="ta6_flange"/>
</robot>
