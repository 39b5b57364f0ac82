<robot name="negative_mass">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <mass value="-2.0"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
  </joint>
</robot>
