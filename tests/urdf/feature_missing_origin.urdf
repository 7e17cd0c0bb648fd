<?xml version="1.0"?>
<!-- missing origins (identity), a missing axis (x), an inertial without origin, origin without rpy, a massless fixed link -->
<!-- rtd-test: tip=l2 joints=j1,j2 -->
<robot name="bare">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l1">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.012" iyz="0" izz="0.008"/>
    </inertial>
  </link>
  <joint name="marker_joint" type="fixed">
    <parent link="l1"/>
    <child link="marker"/>
  </joint>
  <link name="marker"/>
  <joint name="j2" type="revolute">
    <parent link="marker"/>
    <child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.1 0.05 0"/>
      <mass value="0.8"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
</robot>
