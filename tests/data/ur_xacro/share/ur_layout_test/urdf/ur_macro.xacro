<?xml version="1.0"?>
<!-- axiscal's test arm, its joints placed as ur_description's ur_macro.xacro places them: a
     base_link turned by pi about z into base_link_inertia, then six revolute joints about
     their z axes, each at the origin the kinematics YAML gives under its key (shoulder,
     upper_arm, forearm, wrist_1, wrist_2, wrist_3), then the flange and tool0 frames. No
     meshes, inertias or limits from any real arm: only the kinematics matter here. -->
<robot xmlns:xacro="http://wiki.ros.org/xacro">
  <xacro:include filename="$(find ur_layout_test)/urdf/inc/ur_common.xacro"/>

  <xacro:macro name="ur_joint" params="tf_prefix name parent child key">
    <xacro:property name="o" value="${sec_kinematics[key]}"/>
    <joint name="${tf_prefix}${name}" type="revolute">
      <parent link="${tf_prefix}${parent}"/>
      <child link="${tf_prefix}${child}"/>
      <origin xyz="${o['x']} ${o['y']} ${o['z']}" rpy="${o['roll']} ${o['pitch']} ${o['yaw']}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${-2 * pi}" upper="${2 * pi}" effort="150" velocity="3.14"/>
    </joint>
  </xacro:macro>

  <xacro:macro name="ur_arm" params="tf_prefix parent *origin kinematics_parameters_file">
    <xacro:read_kinematics kinematics_parameters_file="${kinematics_parameters_file}"/>

    <joint name="${tf_prefix}base_joint" type="fixed">
      <xacro:insert_block name="origin"/>
      <parent link="${parent}"/>
      <child link="${tf_prefix}base_link"/>
    </joint>
    <link name="${tf_prefix}base_link"/>
    <link name="${tf_prefix}base_link_inertia"/>
    <link name="${tf_prefix}shoulder_link"/>
    <link name="${tf_prefix}upper_arm_link"/>
    <link name="${tf_prefix}forearm_link"/>
    <link name="${tf_prefix}wrist_1_link"/>
    <link name="${tf_prefix}wrist_2_link"/>
    <link name="${tf_prefix}wrist_3_link"/>
    <link name="${tf_prefix}flange"/>
    <link name="${tf_prefix}tool0"/>

    <joint name="${tf_prefix}base_link-base_link_inertia" type="fixed">
      <parent link="${tf_prefix}base_link"/>
      <child link="${tf_prefix}base_link_inertia"/>
      <origin xyz="0 0 0" rpy="0 0 ${pi}"/>
    </joint>
    <xacro:ur_joint tf_prefix="${tf_prefix}" name="shoulder_pan_joint"
                    parent="base_link_inertia" child="shoulder_link" key="shoulder"/>
    <xacro:ur_joint tf_prefix="${tf_prefix}" name="shoulder_lift_joint"
                    parent="shoulder_link" child="upper_arm_link" key="upper_arm"/>
    <xacro:ur_joint tf_prefix="${tf_prefix}" name="elbow_joint"
                    parent="upper_arm_link" child="forearm_link" key="forearm"/>
    <xacro:ur_joint tf_prefix="${tf_prefix}" name="wrist_1_joint"
                    parent="forearm_link" child="wrist_1_link" key="wrist_1"/>
    <xacro:ur_joint tf_prefix="${tf_prefix}" name="wrist_2_joint"
                    parent="wrist_1_link" child="wrist_2_link" key="wrist_2"/>
    <xacro:ur_joint tf_prefix="${tf_prefix}" name="wrist_3_joint"
                    parent="wrist_2_link" child="wrist_3_link" key="wrist_3"/>
    <joint name="${tf_prefix}wrist_3-flange" type="fixed">
      <parent link="${tf_prefix}wrist_3_link"/>
      <child link="${tf_prefix}flange"/>
      <origin xyz="0 0 0" rpy="0 ${-pi / 2} ${-pi / 2}"/>
    </joint>
    <joint name="${tf_prefix}flange-tool0" type="fixed">
      <parent link="${tf_prefix}flange"/>
      <child link="${tf_prefix}tool0"/>
      <origin xyz="0 0 0" rpy="${pi / 2} 0 ${pi / 2}"/>
    </joint>

    <!-- Where ur_description hands the hash to the driver, which compares it with the
         controller's own calibration at start-up. -->
    <ros2_control name="${tf_prefix}ur" type="system">
      <hardware>
        <plugin>ur_robot_driver/URPositionHardwareInterface</plugin>
        <param name="kinematics/hash">${kinematics_hash}</param>
      </hardware>
    </ros2_control>
  </xacro:macro>
</robot>
