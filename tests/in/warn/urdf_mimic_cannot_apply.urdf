<robot name="hand">
  <link name="palm">
    <inertial>
      <mass value="0.5"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>
  <link name="finger">
    <inertial>
      <origin xyz="0.05 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <link name="pad">
    <inertial>
      <mass value="0.01"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="1e-6" iyz="0" izz="1e-6"/>
    </inertial>
  </link>
  <link name="thumb">
    <inertial>
      <origin xyz="0.03 0 0"/>
      <mass value="0.04"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/>
    </inertial>
  </link>
  <joint name="finger_joint" type="revolute">
    <parent link="palm"/>
    <child link="finger"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.5"/>
  </joint>
  <joint name="pad_joint" type="fixed">
    <parent link="finger"/>
    <child link="pad"/>
    <mimic joint="finger_joint" multiplier="0.5"/>
  </joint>
  <joint name="thumb_joint" type="revolute">
    <parent link="palm"/>
    <child link="thumb"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.0"/>
    <mimic joint="pad_joint"/>
  </joint>
</robot>
