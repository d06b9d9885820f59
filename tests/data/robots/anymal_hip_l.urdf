<?xml version="1.0"?>
<!--
  Written for axiscal's tests (tests/published_meshes.rs); not copied from any description.
  One link drawing one vendored published mesh at the origin, in a flat colour, so that the
  pixels where the mesh's independent geometry (the .geometry.json beside it) says it is can
  be checked: ANYmal B's left hip, 14 COLLADA geometries of which one is empty (mesh-loader
  made it a part without triangles, which axiscal warned was not drawn).
  The package example-robot-data is the folder beside this file. The revolute joint and its
  empty link are there because axiscal's models need one, so that axiscal render can draw it as a model.
-->
<robot name="anymal_hip_l">
  <material name="test_red"><color rgba="0.8 0.05 0.05 1"/></material>
  <link name="anymal_hip_l">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package://example-robot-data/robots/anymal_b_simple_description/meshes/hip/anymal_hip_l.dae"/>
      </geometry>
      <material name="test_red"/>
    </visual>
  </link>
  <link name="tip"/>
  <joint name="turn" type="revolute">
    <parent link="anymal_hip_l"/>
    <child link="tip"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="1" velocity="1"/>
  </joint>
</robot>
