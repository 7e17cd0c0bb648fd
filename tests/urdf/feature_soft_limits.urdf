<?xml version="1.0"?>
<!-- safety_controller soft limits (a missing soft limit is the hard one) -->
<!-- rtd-test: tip=l3 joints=j1,j2,j3 q_min=-2,-1,-0.5 q_max=2,1.5,0.5 q_soft_min=-1.9,-1,-0.45 q_soft_max=1.8,1.2,0.5 -->
<robot name="soft">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" effort="50" velocity="3"/>
    <safety_controller soft_lower_limit="-1.9" soft_upper_limit="1.8" k_position="100" k_velocity="10"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1.5" effort="50" velocity="3"/>
    <safety_controller soft_upper_limit="1.2" k_velocity="10"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="j3" type="prismatic">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-0.5" upper="0.5" effort="100" velocity="0.5"/>
    <safety_controller soft_lower_limit="-0.45" k_velocity="10"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/>
    </inertial>
  </link>
</robot>
