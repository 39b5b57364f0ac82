<robot name="bad_name">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="fore-arm"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="arm"/>
    <child link="fore-arm"/>
    <limit lower="1.0" upper="-1.0" effort="1" velocity="1"/>
  </joint>
</robot>
