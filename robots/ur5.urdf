<?xml version="1.0"?>
<!--
  Universal Robots UR5, written for this repository's tests in the style of ROS-Industrial's
  ur_description (kinematics: d1 = 0.089159, a2 = -0.425, a3 = -0.39225, d4 = 0.10915,
  d5 = 0.09465, d6 = 0.0823 m; link masses as published by Universal Robots). The inertia
  tensors are those of ur_description's cylinder approximations. As in that file, the right
  angles are written with nine decimals (1.570796325): the importer takes angles within 1e-5 rad
  of a multiple of 90 degrees as exact.
  It exercises the URDF importer: axes along y and z, fixed joints at both ends (a base plate
  whose mass is dropped, an end-effector frame), inertial origins with a rotation.
-->
<robot name="ur5">
  <link name="world"/>
  <joint name="world_joint" type="fixed">
    <parent link="world"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.00443333156" ixy="0" ixz="0" iyy="0.00443333156" iyz="0" izz="0.0072"/>
    </inertial>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="150" velocity="3.15"/>
  </joint>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.010267495893" ixy="0" ixz="0" iyy="0.010267495893" iyz="0" izz="0.00666"/>
    </inertial>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.570796325 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="150" velocity="3.15"/>
  </joint>
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="0 0 0.28" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.22689067591" ixy="0" ixz="0" iyy="0.22689067591" iyz="0" izz="0.0151074"/>
    </inertial>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.14159265" upper="3.14159265" effort="150" velocity="3.15"/>
  </joint>
  <link name="forearm_link">
    <inertial>
      <origin xyz="0 0 0.25" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.049443313556" ixy="0" ixz="0" iyy="0.049443313556" iyz="0" izz="0.004095"/>
    </inertial>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.570796325 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_1_link">
    <inertial>
      <!-- A tensor given in rotated axes: the importer turns it into the link frame. -->
      <origin xyz="0 0.0093 0" rpy="1.570796325 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00255989897604" ixy="0" ixz="0" iyy="0.00255989897604" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 0.093 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0 0.09465" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00255989897604" ixy="0" ixz="0" iyy="0.00255989897604" iyz="0" izz="0.0021942"/>
    </inertial>
  </link>
  <joint name="wrist_3_joint" type="continuous">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit effort="28" velocity="3.2"/>
  </joint>
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0.0650 0" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="0.000084015" ixy="0" ixz="0" iyy="0.000084015" iyz="0" izz="0.000132117"/>
    </inertial>
  </link>
  <joint name="ee_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="ee_link"/>
    <origin xyz="0 0.0823 0" rpy="0 0 1.570796325"/>
  </joint>
  <link name="ee_link"/>
</robot>
