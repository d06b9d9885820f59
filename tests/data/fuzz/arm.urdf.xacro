<?xml version="1.0"?>
<robot name="arm" xmlns:xacro="http://www.ros.org/wiki/xacro">
  <xacro:arg name="upper" default="0.4"/>
  <xacro:arg name="with_tool" default="false"/>
  <xacro:property name="base_h" value="0.1"/>
  <xacro:macro name="revolute" params="name parent child z">
    <joint name="${name}" type="revolute">
      <parent link="${parent}"/><child link="${child}"/>
      <origin xyz="0 0 ${z}" rpy="0 ${pi/2} 0"/>
      <axis xyz="0 0 1"/>
      <limit effort="1" lower="-3" upper="3" velocity="1"/>
    </joint>
  </xacro:macro>
  <link name="base"/><link name="l1"/><link name="l2"/>
  <xacro:revolute name="j1" parent="base" child="l1" z="${base_h}"/>
  <xacro:revolute name="j2" parent="l1" child="l2" z="$(arg upper)"/>
  <xacro:if value="$(arg with_tool)">
    <link name="tool"/>
    <joint name="tool_joint" type="fixed"><parent link="l2"/><child link="tool"/></joint>
  </xacro:if>
  <xacro:unless value="$(arg with_tool)">
    <link name="no_tool"/>
    <joint name="no_tool_joint" type="fixed"><parent link="l2"/><child link="no_tool"/></joint>
  </xacro:unless>
</robot>
