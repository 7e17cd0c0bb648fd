<?xml version="1.0"?>
<!-- continuous joints (Pinocchio's take cos, sin), one without a <limit> (velocity and effort unknown, with a warning) -->
<!-- rtd-test: tip=l3 joints=spin,arm,wheel types=continuous,revolute,continuous warn="joint 'wheel': has no <limit>: velocity and effort limits stored as unknown" info-velocity=4,3,nan -->
<robot name="wheels">
  <link name="base"/>
  <joint name="spin" type="continuous">
    <parent link="base"/>
    <child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit effort="40" velocity="4"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0.05 0 0.05" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="arm" type="revolute">
    <parent link="l1"/>
    <child link="l2"/>
    <origin xyz="0.1 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.2 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="wheel" type="continuous">
    <parent link="l2"/>
    <child link="l3"/>
    <origin xyz="0.4 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
  </joint>
  <link name="l3">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
</robot>
