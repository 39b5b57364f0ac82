<robot name="ur_like">
  <link name="base"/>
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 1.5708"/>
      <mass value="3.7"/>
      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/>
    </inertial>
  </link>
  <link name="tool"/>
  <joint name="shoulder_pan" type="continuous">
    <origin xyz="0 0 0.089" rpy="0 1.570796325 0"/>
    <parent link="base"/>
    <child link="shoulder_link"/>
    <axis xyz="0 0 1"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <origin xyz="0 0.1 0" rpy="-3.14159265 4.6e-8 0.3"/>
    <parent link="shoulder_link"/>
    <child link="tool"/>
  </joint>
</robot>
