<robot name="not_a_number">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <mass value="one"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>
    </inertial>
  </link>
  <joint name="shoulder" type="continuous">
    <parent link="base"/>
    <child link="arm"/>
  </joint>
</robot>
