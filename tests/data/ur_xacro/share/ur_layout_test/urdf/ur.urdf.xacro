<?xml version="1.0"?>
<!-- The top-level file of axiscal's test arm in ur_description's layout (see
     tests/data/ur_xacro/README.md): it takes the same arguments as ur_description's
     ur.urdf.xacro and hands the kinematics YAML to the arm's macro. -->
<robot xmlns:xacro="http://wiki.ros.org/xacro" name="$(arg name)">
  <xacro:arg name="name" default="ur"/>
  <xacro:arg name="ur_type" default="ur5e"/>
  <xacro:arg name="tf_prefix" default=""/>
  <xacro:arg name="kinematics_params"
             default="$(find ur_layout_test)/config/$(arg ur_type)/default_kinematics.yaml"/>

  <xacro:include filename="$(find ur_layout_test)/urdf/ur_macro.xacro"/>

  <link name="world"/>
  <xacro:ur_arm tf_prefix="$(arg tf_prefix)" parent="world"
                kinematics_parameters_file="$(arg kinematics_params)">
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </xacro:ur_arm>
</robot>
