<?xml version="1.0"?>
<!-- inertial frames rotated against the link frame (pitch = pi/2 included), full tensors -->
<!-- rtd-test: tip=l3 joints=j1,j2,j3 -->
<robot name="rotinertia">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.03 -0.02 0.1" rpy="0.4 -0.3 1.1"/>
      <mass value="2.0"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.015"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.05 0 0.2" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.2 0.01 0" rpy="1.5707963267948966 0.2 -2.5"/>
      <mass value="1.5"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="j3" type="revolute">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0.05 0 0.01" rpy="0 1.5707963267948966 0"/>
      <mass value="0.6"/>
      <inertia ixx="0.004" ixy="0.0005" ixz="-0.0003" iyy="0.003" iyz="0.0002" izz="0.002"/>
    </inertial>
  </link>
</robot>
