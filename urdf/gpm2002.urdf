<?xml version="1.0"?>
<!-- Written by gpm.urdf.write_urdf; SI units; gpm2002 three serial chains. -->
<robot name="gpm2002">
  <link name="base"/>
  <joint name="a1" type="revolute">
    <parent link="base"/>
    <child link="La1"/>
    <origin xyz="0.0 0.25 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e4" upper="1e4" effort="1e4" velocity="1e4"/>
  </joint>
  <link name="La1">
    <inertial>
      <origin xyz="0.1156 0 0" rpy="0 0 0"/>
      <mass value="1.2525"/>
      <inertia ixx="0.0124" ixy="0" ixz="0" iyy="0.0124" iyz="0" izz="0.0124"/>
    </inertial>
  </link>
  <joint name="b1" type="revolute">
    <parent link="La1"/>
    <child link="Lb1"/>
    <origin xyz="0.244 0.0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e4" upper="1e4" effort="1e4" velocity="1e4"/>
  </joint>
  <link name="Lb1">
    <inertial>
      <origin xyz="0.1621 0 0" rpy="0 0 0"/>
      <mass value="1.0771"/>
      <inertia ixx="0.0098" ixy="0" ixz="0" iyy="0.0098" iyz="0" izz="0.0098"/>
    </inertial>
  </link>
  <joint name="tip1_joint" type="fixed">
    <parent link="Lb1"/>
    <child link="tip1"/>
    <origin xyz="0.244 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip1"/>
  <joint name="a2" type="revolute">
    <parent link="base"/>
    <child link="La2"/>
    <origin xyz="0.433 0.0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e4" upper="1e4" effort="1e4" velocity="1e4"/>
  </joint>
  <link name="La2">
    <inertial>
      <origin xyz="0.0657 0 0" rpy="0 0 0"/>
      <mass value="1.3663"/>
      <inertia ixx="0.0122" ixy="0" ixz="0" iyy="0.0122" iyz="0" izz="0.0122"/>
    </inertial>
  </link>
  <joint name="b2" type="revolute">
    <parent link="La2"/>
    <child link="Lb2"/>
    <origin xyz="0.244 0.0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e4" upper="1e4" effort="1e4" velocity="1e4"/>
  </joint>
  <link name="Lb2">
    <inertial>
      <origin xyz="0.1096 0 0" rpy="0 0 0"/>
      <mass value="0.4132"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0036"/>
    </inertial>
  </link>
  <joint name="tip2_joint" type="fixed">
    <parent link="Lb2"/>
    <child link="tip2"/>
    <origin xyz="0.244 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip2"/>
  <joint name="a3" type="revolute">
    <parent link="base"/>
    <child link="La3"/>
    <origin xyz="0.433 0.5 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e4" upper="1e4" effort="1e4" velocity="1e4"/>
  </joint>
  <link name="La3">
    <inertial>
      <origin xyz="0.0657 0 0" rpy="0 0 0"/>
      <mass value="1.3663"/>
      <inertia ixx="0.0122" ixy="0" ixz="0" iyy="0.0122" iyz="0" izz="0.0122"/>
    </inertial>
  </link>
  <joint name="b3" type="revolute">
    <parent link="La3"/>
    <child link="Lb3"/>
    <origin xyz="0.244 0.0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1e4" upper="1e4" effort="1e4" velocity="1e4"/>
  </joint>
  <link name="Lb3">
    <inertial>
      <origin xyz="0.1096 0 0" rpy="0 0 0"/>
      <mass value="0.4132"/>
      <inertia ixx="0.0036" ixy="0" ixz="0" iyy="0.0036" iyz="0" izz="0.0036"/>
    </inertial>
  </link>
  <joint name="tip3_joint" type="fixed">
    <parent link="Lb3"/>
    <child link="tip3"/>
    <origin xyz="0.244 0 0" rpy="0 0 0"/>
  </joint>
  <link name="tip3"/>
</robot>
