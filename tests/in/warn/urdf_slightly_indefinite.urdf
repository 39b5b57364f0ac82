<robot name="antenna">
  <link name="base">
    <inertial>
      <mass value="10"/>
      <inertia ixx="0.5" ixy="0" ixz="0" iyy="0.5" iyz="0" izz="0.2"/>
    </inertial>
  </link>
  <link name="antenna_link">
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="1.2e-8" ixy="2.5e-8" ixz="0" iyy="1.1e-8" iyz="0" izz="2.0e-8"/>
    </inertial>
  </link>
  <joint name="antenna_joint" type="fixed">
    <parent link="base"/>
    <child link="antenna_link"/>
  </joint>
</robot>
