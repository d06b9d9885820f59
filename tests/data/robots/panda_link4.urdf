<?xml version="1.0"?>
<!--
  Written for axiscal's tests (tests/published_meshes.rs); not copied from any description.
  One link drawing one vendored published mesh at the origin, in a flat colour, so that the
  pixels where the mesh's independent geometry (the .geometry.json beside it) says it is can
  be checked: Franka Panda link 4, four parts under a 3 mm node offset (mesh-loader 0.1.13 dropped it).
  The package example-robot-data is the folder beside this file. The revolute joint and its
  empty link are there because axiscal's models need one, so that axiscal render can draw it as a model.
-->
<robot name="panda_link4">
  <material name="test_red"><color rgba="0.8 0.05 0.05 1"/></material>
  <link name="panda_link4">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://example-robot-data/robots/panda_description/meshes/visual/link4.dae"/>
      </geometry>
      <material name="test_red"/>
    </visual>
  </link>
  <link name="tip"/>
  <joint name="turn" type="revolute">
    <parent link="panda_link4"/>
    <child link="tip"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="1"/>
  </joint>
</robot>
