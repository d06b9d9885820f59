<?xml version="1.0"?>
<!--
  Written for axiscal's tests; not copied from any published description.

  TALOS (example-robot-data 6.0.0, robots/talos_data/robots/talos_full_v2.urdf and
  talos_full_v2_box.urdf, 93 mesh names each) writes its mesh names with THREE slashes, e.g.
      filename="package:///example-robot-data/robots/talos_data/meshes/torso/torso_1.STL"
  This file uses the same form. The package, example-robot-data, is the folder beside this
  file (or pass package-path example-robot-data=tests/data/robots/example-robot-data).

  - foot: a vendored mesh (Solo's solo_foot.stl, a binary STL with a "solid" header), so the
    name must resolve AND the mesh must draw.
  - torso_1_link: TALOS's own name, verbatim; the mesh is deliberately not vendored (see
    README.md, licence), so it must resolve to
    example-robot-data/robots/talos_data/meshes/torso/torso_1.STL and then be reported missing.
-->
<robot name="package_triple_slash">
  <link name="foot">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package:///example-robot-data/robots/solo_description/meshes/stl/with_foot/solo_foot.stl" scale="1 1 1"/>
      </geometry>
    </visual>
  </link>
  <link name="torso_1_link">
    <visual>
      <origin rpy="0 0 0" xyz="0 0 0"/>
      <geometry>
        <mesh filename="package:///example-robot-data/robots/talos_data/meshes/torso/torso_1.STL" scale="1 1 1"/>
      </geometry>
    </visual>
  </link>
  <joint name="foot_to_torso" type="fixed">
    <parent link="foot"/>
    <child link="torso_1_link"/>
    <origin rpy="0 0 0" xyz="0 0 0.1"/>
  </joint>
</robot>
