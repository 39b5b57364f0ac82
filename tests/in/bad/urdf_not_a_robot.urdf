<?xml version="1.0"?>
<model name="not_urdf">
  <link name="base"/>
</model>
