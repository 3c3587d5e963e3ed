<?xml version="1.0"?>
<robot name="chain">
  <link name="l0"/>
  <link name="l1"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="l0"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l2"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l3"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l4"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l5"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l6"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l7"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j7" type="revolute"><parent link="l6"/><child link="l7"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l8"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j8" type="revolute"><parent link="l7"/><child link="l8"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l9"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j9" type="revolute"><parent link="l8"/><child link="l9"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l10"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j10" type="revolute"><parent link="l9"/><child link="l10"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l11"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j11" type="revolute"><parent link="l10"/><child link="l11"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>
  <link name="l12"><inertial><origin xyz="0 0 0.05" rpy="1.5708 0 0"/><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="j12" type="revolute"><parent link="l11"/><child link="l12"/><origin xyz="0 0 0.1" rpy="0 1.570796325 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="10" velocity="1"/></joint>

</robot>
