<robot name="gripper">
  <link name="base">
    <inertial>
      <mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/>
    </inertial>
  </link>
  <link name="left">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <link name="right">
    <inertial>
      <mass value="0.1"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <link name="camera"/>
  <joint name="left_finger" type="prismatic">
    <parent link="base"/>
    <child link="left"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20"/>
    <dynamics damping="0.5" friction="1.0"/>
  </joint>
  <joint name="right_finger" type="prismatic">
    <parent link="base"/>
    <child link="right"/>
    <axis xyz="0 1 0"/>
    <limit lower="-0.04" upper="0" velocity="0.2"/>
    <mimic joint="left_finger" multiplier="-2"/>
    <dynamics damping="0.25" friction="0.5"/>
  </joint>
  <joint name="camera_mount" type="fixed">
    <parent link="base"/>
    <child link="camera"/>
    <dynamics damping="0.1" friction="0"/>
  </joint>
</robot>
