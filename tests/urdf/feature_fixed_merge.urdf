<?xml version="1.0"?>
<!-- fixed children merged into their moving parent (rotated origins, offset and rotated inertials, a chain of two), mass on the fixed base ignored, a fixed chain to the tool frame -->
<!-- rtd-test: tip=tool joints=j1,j2 mass=3.5,1.25 -->
<robot name="merge">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="base_plate_joint" type="fixed">
    <parent link="base"/>
    <child link="plate"/>
    <origin xyz="0 0 0.01" rpy="0 0 0.5"/>
  </joint>
  <link name="plate">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="plate"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.0"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="sensor_joint" type="fixed">
    <parent link="link1"/>
    <child link="sensor"/>
    <origin xyz="0.1 0.05 0.2" rpy="0.3 0.2 -0.4"/>
  </joint>
  <link name="sensor">
    <inertial>
      <origin xyz="0.02 0 0.01" rpy="0.5 0 0.2"/>
      <mass value="1.0"/>
      <inertia ixx="0.003" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.0015"/>
    </inertial>
  </link>
  <joint name="cap_joint" type="fixed">
    <parent link="sensor"/>
    <child link="cap"/>
    <origin xyz="0 0 0.05" rpy="0 1.0 0"/>
  </joint>
  <link name="cap">
    <inertial>
      <origin xyz="0 0.01 0" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.0004" ixy="0" ixz="0" iyy="0.0005" iyz="0" izz="0.0006"/>
    </inertial>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="0 0.1 0.3" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <joint name="flange_joint" type="fixed">
    <parent link="link2"/>
    <child link="flange"/>
    <origin xyz="0.3 0 0" rpy="0 0.3 0"/>
  </joint>
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0.01" rpy="0 0 0"/>
      <mass value="0.25"/>
      <inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/>
    </inertial>
  </link>
  <joint name="tool_joint" type="fixed">
    <parent link="flange"/>
    <child link="tool"/>
    <origin xyz="0 0 0.05" rpy="0.1 0.2 0.3"/>
  </joint>
  <link name="tool"/>
</robot>
