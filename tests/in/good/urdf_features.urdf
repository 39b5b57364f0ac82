<?xml version="1.0"?>
<!-- Every URDF feature the front end maps: a rotated inertial frame, fixed joints
     (merged), continuous, revolute, prismatic, planar about an oblique axis,
     floating, an oblique axis, a mimic, a massless root and names that are
     not identifiers. -->
<robot name="urdf features">
  <link name="world"/>
  <link name="base-link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0.3 -0.2 0.1"/>
      <mass value="5"/>
      <inertia ixx="0.2" ixy="0.01" ixz="0" iyy="0.3" iyz="0.02" izz="0.25"/>
    </inertial>
  </link>
  <link name="mount">
    <inertial>
      <origin xyz="0.05 0 0" rpy="0 0 0.5"/>
      <mass value="1"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/>
    </inertial>
  </link>
  <link name="upper">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="fore">
    <inertial>
      <origin xyz="0.15 0 0" rpy="1.5707963267948966 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.011"/>
    </inertial>
  </link>
  <link name="slider">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="finger_a">
    <inertial>
      <origin xyz="0 -0.02 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <link name="finger_b">
    <inertial>
      <origin xyz="0 0.02 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <link name="puck">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="2e-4" iyz="0" izz="3e-4"/>
    </inertial>
  </link>
  <link name="drone">
    <inertial>
      <mass value="0.8"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.007"/>
    </inertial>
  </link>
  <joint name="anchor" type="fixed">
    <parent link="world"/>
    <child link="base-link"/>
    <origin xyz="0 0 0.3"/>
  </joint>
  <joint name="mount_joint" type="fixed">
    <parent link="base-link"/>
    <child link="mount"/>
    <origin xyz="0.1 0 0.2" rpy="0 0.4 0"/>
  </joint>
  <joint name="shoulder" type="continuous">
    <parent link="mount"/>
    <child link="upper"/>
    <origin xyz="0 0 0.05"/>
    <axis xyz="1 2 2"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="upper"/>
    <child link="fore"/>
    <origin xyz="0.4 0 0" rpy="0 0 0.2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="30" velocity="3"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="fore"/>
    <child link="slider"/>
    <origin xyz="0.3 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="0" upper="0.1" effort="100" velocity="0.5"/>
  </joint>
  <joint name="finger_a_joint" type="prismatic">
    <parent link="slider"/>
    <child link="finger_a"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
  </joint>
  <joint name="finger_b_joint" type="prismatic">
    <parent link="slider"/>
    <child link="finger_b"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="10" velocity="0.1"/>
    <mimic joint="finger_a_joint" multiplier="1" offset="0.001"/>
  </joint>
  <joint name="puck_joint" type="planar">
    <parent link="base-link"/>
    <child link="puck"/>
    <origin xyz="-0.2 0 0"/>
    <axis xyz="0 1 1"/>
  </joint>
  <joint name="drone_joint" type="floating">
    <parent link="world"/>
    <child link="drone"/>
    <origin xyz="0 0 2"/>
  </joint>
</robot>
