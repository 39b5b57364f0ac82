<robot name="mimic_unknown">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <origin xyz="0.1 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <link name="finger"/>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
  </joint>
  <joint name="finger_joint" type="continuous">
    <parent link="arm"/>
    <child link="finger"/>
    <mimic joint="elbow" multiplier="2"/>
  </joint>
</robot>
