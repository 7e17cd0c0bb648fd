<?xml version="1.0"?>
<!-- a two-branch tree (joint names in an order different from the file's, as Pinocchio sorts them) with the tool frame on one branch, and armature on two joints -->
<!-- rtd-test: tip=left_hand joints=torso,z_left_shoulder,z_left_elbow,a_right_shoulder,a_right_elbow opts="armature=torso=0.1,a_right_elbow=0.02" -->
<robot name="tree">
  <link name="base"/>
  <joint name="torso" type="revolute">
    <parent link="base"/>
    <child link="torso_link"/>
    <origin xyz="0 0 0.3" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="torso_link">
    <inertial>
      <origin xyz="0 0 0.2" rpy="0 0 0"/>
      <mass value="5.0"/>
      <inertia ixx="0.2" ixy="0" ixz="0" iyy="0.2" iyz="0" izz="0.05"/>
    </inertial>
  </link>
  <joint name="z_left_shoulder" type="revolute">
    <parent link="torso_link"/>
    <child link="left_upper"/>
    <origin xyz="0 0.2 0.4" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <joint name="a_right_shoulder" type="revolute">
    <parent link="torso_link"/>
    <child link="right_upper"/>
    <origin xyz="0 -0.2 0.4" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="left_upper">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.5"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="right_upper">
    <inertial>
      <origin xyz="0.15 0 0" rpy="0 0 0"/>
      <mass value="1.4"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="z_left_elbow" type="revolute">
    <parent link="left_upper"/>
    <child link="left_fore"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <joint name="a_right_elbow" type="revolute">
    <parent link="right_upper"/>
    <child link="right_fore"/>
    <origin xyz="0.3 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="2.5" effort="50" velocity="3"/>
  </joint>
  <link name="left_fore">
    <inertial>
      <origin xyz="0.12 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.004"/>
    </inertial>
  </link>
  <link name="right_fore">
    <inertial>
      <origin xyz="0.12 0 0.01" rpy="0 0 0"/>
      <mass value="0.9"/>
      <inertia ixx="0.021" ixy="-0.0011" ixz="0.0007" iyy="0.018" iyz="-0.0009" izz="0.012"/>
    </inertial>
  </link>
  <joint name="left_hand_joint" type="fixed">
    <parent link="left_fore"/>
    <child link="left_hand"/>
    <origin xyz="0.25 0 0" rpy="0 0 0.4"/>
  </joint>
  <link name="left_hand">
    <inertial>
      <origin xyz="0.03 0 0" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.0003" ixy="0" ixz="0" iyy="0.0003" iyz="0" izz="0.0003"/>
    </inertial>
  </link>
</robot>
