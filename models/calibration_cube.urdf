<?xml version="1.0"?>
<!--
  The calibration cube of the paper's camera system (WATSMART): a pre-surveyed frame, 21 inches
  (533.4 mm) on a side, manufactured to 0.1 mm. The measurement frame runs along its edges:
  the origin at one corner, x, y and z along the three edges that meet there. Every measurement
  axiscal reads is in this frame. Units: metres and radians. Edges are 20 mm square bars, and
  the eight corners carry 30 mm survey targets.
-->
<robot name="calibration_cube">
  <material name="cube_aluminium"><color rgba="0.78 0.79 0.80 1"/></material>
  <material name="survey_target"><color rgba="0.95 0.55 0.10 1"/></material>
  <link name="measurement_frame">
    <visual name="edge_1">
      <origin xyz="0.2667 0.0 0.0" rpy="0 0 0"/>
      <geometry><box size="0.5534 0.02 0.02"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_2">
      <origin xyz="0.2667 0.0 0.5334" rpy="0 0 0"/>
      <geometry><box size="0.5534 0.02 0.02"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_3">
      <origin xyz="0.2667 0.5334 0.0" rpy="0 0 0"/>
      <geometry><box size="0.5534 0.02 0.02"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_4">
      <origin xyz="0.2667 0.5334 0.5334" rpy="0 0 0"/>
      <geometry><box size="0.5534 0.02 0.02"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_5">
      <origin xyz="0.0 0.2667 0.0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.5534 0.02"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_6">
      <origin xyz="0.0 0.2667 0.5334" rpy="0 0 0"/>
      <geometry><box size="0.02 0.5534 0.02"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_7">
      <origin xyz="0.5334 0.2667 0.0" rpy="0 0 0"/>
      <geometry><box size="0.02 0.5534 0.02"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_8">
      <origin xyz="0.5334 0.2667 0.5334" rpy="0 0 0"/>
      <geometry><box size="0.02 0.5534 0.02"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_9">
      <origin xyz="0.0 0.0 0.2667" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.5534"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_10">
      <origin xyz="0.0 0.5334 0.2667" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.5534"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_11">
      <origin xyz="0.5334 0.0 0.2667" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.5534"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="edge_12">
      <origin xyz="0.5334 0.5334 0.2667" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.5534"/></geometry>
      <material name="cube_aluminium"/>
    </visual>
    <visual name="corner_1">
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="survey_target"/>
    </visual>
    <visual name="corner_2">
      <origin xyz="0.5334 0.0 0.0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="survey_target"/>
    </visual>
    <visual name="corner_3">
      <origin xyz="0.0 0.5334 0.0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="survey_target"/>
    </visual>
    <visual name="corner_4">
      <origin xyz="0.5334 0.5334 0.0" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="survey_target"/>
    </visual>
    <visual name="corner_5">
      <origin xyz="0.0 0.0 0.5334" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="survey_target"/>
    </visual>
    <visual name="corner_6">
      <origin xyz="0.5334 0.0 0.5334" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="survey_target"/>
    </visual>
    <visual name="corner_7">
      <origin xyz="0.0 0.5334 0.5334" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="survey_target"/>
    </visual>
    <visual name="corner_8">
      <origin xyz="0.5334 0.5334 0.5334" rpy="0 0 0"/>
      <geometry><sphere radius="0.015"/></geometry>
      <material name="survey_target"/>
    </visual>
  </link>
</robot>
