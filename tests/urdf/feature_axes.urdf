<?xml version="1.0"?>
<!-- rotated joint origins (pitch = pi/2 included) and axes that are not unit vectors or not along z -->
<!-- rtd-test: tip=l5 joints=j1,j2,j3,j4,j5 types=revolute,revolute,revolute,revolute,prismatic -->
<robot name="axes">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.2" rpy="0.1 0.2 0.3"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.01 0.02 0.1" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.05 0 0.2" rpy="0 1.5707963267948966 0"/>
    <axis xyz="0 2 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.1 0 0.01" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.3 0 0" rpy="-1.5707963267948966 0 2.0"/>
    <axis xyz="1 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0 0.05 0.05" rpy="0 0 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="j4" type="revolute">
    <parent link="l3"/>
    <child link="l4"/>
    <origin xyz="0 0.1 0.1" rpy="3.141592653589793 0.4 -0.7"/>
    <axis xyz="-0.3 0.5 0.8"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l4">
    <inertial>
      <origin xyz="0.02 0 0.03" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="j5" type="prismatic">
    <parent link="l4"/>
    <child link="l5"/>
    <origin xyz="0 0 0.05" rpy="0.2 0 0"/>
    <axis xyz="0 0 2"/>
    <limit lower="-0.1" upper="0.1" effort="100" velocity="0.3"/>
  </joint>
  <link name="l5">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/>
    </inertial>
  </link>
</robot>
