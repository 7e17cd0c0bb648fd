<?xml version="1.0"?>
<!-- one revolute joint moving a 1 kg point mass on its own axis (no inertia): the mass matrix is singular -->
<!-- rtd-test: line=6 element="joint 'j1'" reason="a joint moves no mass, inertia or armature (singular mass matrix)" -->
<robot name="bad">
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
      <origin xyz="0 0 0.3" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>
</robot>
