<robot name="dummy_links">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0 0 0.2"/>
      <mass value="3"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="sensor_dummy">
    <inertial>
      <mass value="1e-6"/>
      <inertia ixx="1e-6" ixy="1e-6" ixz="1e-6" iyy="1e-6" iyz="1e-6" izz="1e-6"/>
    </inertial>
  </link>
  <link name="ghost">
    <inertial>
      <mass value="0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 1 0"/>
  </joint>
  <joint name="sensor_mount" type="fixed">
    <parent link="arm"/>
    <child link="sensor_dummy"/>
  </joint>
  <joint name="ghost_mount" type="fixed">
    <parent link="arm"/>
    <child link="ghost"/>
  </joint>
</robot>
