<?xml version="1.0"?>
<!-- Parts the URDF specification makes optional, and elements sdem does not read. -->
<robot name="optional parts">
  <link name="base_link">
    <visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual>
  </link>
  <link name="0">
    <inertial>
      <mass value="1.5"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="fore-arm">
    <inertial>
      <origin xyz="0.2 0 0"/>
      <mass value="1"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="finger"/>
  <joint name="base_link-0" type="revolute">
    <parent link="base_link"/>
    <child link="0"/>
    <limit lower="-1" upper="1"/>
    <safety_controller soft_lower_limit="-0.9" soft_upper_limit="0.9" k_position="10" k_velocity="1"/>
    <calibration rising="0.1"/>
  </joint>
  <joint name="0" type="continuous">
    <origin xyz="0 0 0.3"/>
    <parent link="0"/>
    <child link="fore-arm"/>
    <axis xyz="0 1 0"/>
    <limit effort="5"/>
  </joint>
  <joint name="finger_joint" type="revolute">
    <parent link="fore-arm"/>
    <child link="finger"/>
    <limit lower="0" upper="0.5" velocity="1"/>
    <mimic joint="0"/>
  </joint>
  <transmission name="t0">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="0"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>
    <actuator name="m0"><mechanicalReduction>1</mechanicalReduction></actuator>
  </transmission>
  <gazebo reference="fore-arm"><material>Gazebo/Grey</material></gazebo>
</robot>
