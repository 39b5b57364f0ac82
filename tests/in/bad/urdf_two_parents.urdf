<robot name="two_parents">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="post"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
  </joint>
  <joint name="post_mount" type="fixed">
    <parent link="base"/>
    <child link="post"/>
  </joint>
  <joint name="closing" type="continuous">
    <parent link="post"/>
    <child link="arm"/>
  </joint>
</robot>
