<?xml version="1.0"?>
<!-- nothing moves -->
<!-- rtd-test: line=4 element="robot 'bad'" reason="has no moving joint" -->
<robot name="bad">
  <link name="base"/>
  <joint name="j1" type="fixed">
    <parent link="base"/>
    <child link="l1"/>
  </joint>
  <link name="l1">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>
