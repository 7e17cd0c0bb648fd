<?xml version="1.0"?>
<!-- what the reader does not read is named, not silently dropped: a misspelt element (orgin), a misspelt attribute
     (uper), a joint inside a link; each falls back as in Pinocchio's reader (no origin, upper 0, no joint) -->
<!-- rtd-test: tip=l2 joints=j1,j2 warn="<orgin> of joint 'j2': is not read inside <joint> and is ignored" strict="<joint> in <link>: is not read" -->
<robot name="typos">
  <link name="base"/>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="link1"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
    <joint name="lost" type="revolute">
      <parent link="link1"/>
      <child link="l2"/>
    </joint>
  </link>
  <joint name="j2" type="revolute">
    <parent link="link1"/>
    <child link="l2"/>
    <orgin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" uper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="l2">
    <inertial>
      <origin xyz="0.1 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
</robot>
