<?xml version="1.0"?>
<!-- Reads the kinematics YAML as ur_description's inc/ur_common.xacro does, into properties of
     the caller's scope: its `kinematics` mapping and the `hash` in it. Those are evaluated at
     once, so a file without a hash fails the expansion, as it does there. The macro of
     ur_macro.xacro reads the joints' x, y, z, roll, pitch and yaw from the mapping. -->
<robot xmlns:xacro="http://wiki.ros.org/xacro">
  <xacro:macro name="read_kinematics" params="kinematics_parameters_file">
    <xacro:property name="config_kinematics"
                    value="${xacro.load_yaml(kinematics_parameters_file)}"/>
    <xacro:property name="sec_kinematics" value="${config_kinematics['kinematics']}"
                    scope="parent"/>
    <xacro:property name="kinematics_hash" value="${config_kinematics['kinematics']['hash']}"
                    scope="parent"/>
  </xacro:macro>
</robot>
