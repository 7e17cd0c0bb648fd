<?xml version="1.0"?>
<!-- prismatic joints along the joint frame's z and x, after rotated origins; damping and Coulomb friction -->
<!-- rtd-test: tip=link3 joints=yaw,lift,reach types=revolute,prismatic,prismatic damping=0.1,2,1.5 coulomb=0.2,3,0.5 friction=yes -->
<robot name="slider_arm">
  <link name="base"/>
  <joint name="yaw" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
    <dynamics damping="0.1" friction="0.2"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.05 0 0.1" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="lift" type="prismatic">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0.1 0 0.2" rpy="0.3 -0.2 0.1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.2" upper="0.4" effort="300" velocity="0.5"/>
    <dynamics damping="2" friction="3"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0 0.02 -0.05" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="reach" type="prismatic">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0 0 0.05" rpy="0 1.5707963267948966 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.3" effort="200" velocity="0.4"/>
    <dynamics damping="1.5" friction="0.5"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/>
    </inertial>
  </link>
</robot>
