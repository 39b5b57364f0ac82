<robot name="unknown_type">
  <link name="base"/>
  <link name="arm"/>
  <joint name="shoulder" type="hinge">
    <parent link="base"/>
    <child link="arm"/>
  </joint>
</robot>
