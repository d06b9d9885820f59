<?xml version="1.0"?>
<!--
  Written for axiscal's tests (tests/published_meshes.rs); not copied from any description.
  One link drawing one vendored published mesh at the origin, in a flat colour, so that the
  pixels where the mesh's independent geometry (the .geometry.json beside it) says it is can
  be checked: Solo 12 foot, a binary STL whose header starts with solid (mesh-loader 0.1.13 failed on it).
  The package example-robot-data is the folder beside this file. The revolute joint and its
  empty link are there because axiscal's models need one, so that axiscal render can draw it as a model.
-->
<robot name="solo_foot">
  <material name="test_red"><color rgba="0.8 0.05 0.05 1"/></material>
  <link name="solo_foot">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://example-robot-data/robots/solo_description/meshes/stl/with_foot/solo_foot.stl"/>
      </geometry>
      <material name="test_red"/>
    </visual>
  </link>
  <link name="tip"/>
  <joint name="turn" type="revolute">
    <parent link="solo_foot"/>
    <child link="tip"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="1"/>
  </joint>
</robot>
