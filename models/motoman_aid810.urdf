<?xml version="1.0"?>
<!--
  Yaskawa Motoman AID 810 (6 kg welding arm), kinematic model for axiscal.
  Units: metres and radians (the DH table below is given in mm / deg).

  Distal Denavit-Hartenberg, Angeles' notation: frame i+1 relative to frame i is
  Rz(theta_i) Tz(b_i) Tx(a_i) Rx(alpha_i); joint i turns about Z_i.
      i    a [mm]   b [mm]   alpha [deg]   theta0 [deg]
      1      0       785        90            0
      2    670         0         0           90
      3      0         0        90            0
      4      0       950        90            0
      5      0        90        90          180
      6      0         0         0            0
  base_link = DH frame 1 (Z up, origin on the floor on axis 1); joint_1 origin is identity.
  joint_{i+1} origin in link_i = Rz(theta0_i) Tz(b_i) Tx(a_i) Rx(alpha_i), i.e.
  xyz = (a cos theta0, a sin theta0, b), rpy = (alpha, 0, theta0); every joint axis is local z.
  theta_i = q_i + theta0_i; theta0_2 = +90 deg puts the upper arm vertical at q = 0,
  with the forearm (Z4) horizontal along +x of the base; theta0_5 = 180 deg points the
  flange (Z6) forward along +x. tool0 = link_6 (flange frame).
-->
<robot name="motoman_aid810">
  <material name="yaskawa_blue"><color rgba="0.13 0.33 0.62 1"/></material>
  <material name="dark_grey"><color rgba="0.22 0.22 0.24 1"/></material>
  <material name="flange_metal"><color rgba="0.75 0.76 0.78 1"/></material>

  <link name="base_link">
    <visual name="pedestal">
      <origin xyz="0.0 0.0 0.225" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.175" length="0.45"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <visual name="base_plate">
      <origin xyz="0.0 0.0 0.015" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.45 0.45 0.03"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision name="pedestal">
      <origin xyz="0.0 0.0 0.225" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.175" length="0.45"/></geometry>
    </collision>
    <collision name="base_plate">
      <origin xyz="0.0 0.0 0.015" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.45 0.45 0.03"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.0 0.225" rpy="0 0 0"/>
      <mass value="80.0"/>
      <inertia ixx="1.9625" ixy="0" ixz="0" iyy="1.9625" iyz="0" izz="1.225"/>
    </inertial>
  </link>

  <link name="link_1">
    <visual name="turret">
      <origin xyz="0.0 0.0 0.6175" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.16" length="0.335"/></geometry>
      <material name="yaskawa_blue"/>
    </visual>
    <collision name="turret">
      <origin xyz="0.0 0.0 0.6175" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.16" length="0.335"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.0 0.62" rpy="0 0 0"/>
      <mass value="45.0"/>
      <inertia ixx="0.708844" ixy="0" ixz="0" iyy="0.708844" iyz="0" izz="0.576"/>
    </inertial>
  </link>

  <link name="link_2">
    <visual name="upper_arm">
      <origin xyz="0.0 0.335 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.15 0.67 0.12"/></geometry>
      <material name="yaskawa_blue"/>
    </visual>
    <visual name="shoulder_housing">
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.11" length="0.26"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <visual name="elbow_housing">
      <origin xyz="0.0 0.67 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.09" length="0.22"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision name="upper_arm">
      <origin xyz="0.0 0.335 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.15 0.67 0.12"/></geometry>
    </collision>
    <collision name="shoulder_housing">
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.11" length="0.26"/></geometry>
    </collision>
    <collision name="elbow_housing">
      <origin xyz="0.0 0.67 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.09" length="0.22"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.335 0.0" rpy="0 0 0"/>
      <mass value="28.0"/>
      <inertia ixx="1.081033" ixy="0" ixz="0" iyy="0.0861" iyz="0" izz="1.099933"/>
    </inertial>
  </link>

  <link name="link_3">
    <visual name="elbow_casting">
      <origin xyz="0.0 -0.06 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.18 0.24 0.16"/></geometry>
      <material name="yaskawa_blue"/>
    </visual>
    <collision name="elbow_casting">
      <origin xyz="0.0 -0.06 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.18 0.24 0.16"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 -0.06 0.0" rpy="0 0 0"/>
      <mass value="14.0"/>
      <inertia ixx="0.097067" ixy="0" ixz="0" iyy="0.067667" iyz="0" izz="0.105"/>
    </inertial>
  </link>

  <link name="link_4">
    <visual name="forearm">
      <origin xyz="0.0 0.0 0.545" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.05" length="0.77"/></geometry>
      <material name="yaskawa_blue"/>
    </visual>
    <visual name="wrist_fork">
      <origin xyz="0.0 0.0 0.905" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.1 0.1 0.05"/></geometry>
      <material name="yaskawa_blue"/>
    </visual>
    <collision name="forearm">
      <origin xyz="0.0 0.0 0.545" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.05" length="0.77"/></geometry>
    </collision>
    <collision name="wrist_fork">
      <origin xyz="0.0 0.0 0.905" rpy="0.0 0.0 0.0"/>
      <geometry><box size="0.1 0.1 0.05"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.0 0.54" rpy="0 0 0"/>
      <mass value="12.0"/>
      <inertia ixx="0.6004" ixy="0" ixz="0" iyy="0.6004" iyz="0" izz="0.015"/>
    </inertial>
  </link>

  <link name="link_5">
    <visual name="wrist_housing">
      <origin xyz="0.0 0.0 0.02" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.06" length="0.15"/></geometry>
      <material name="dark_grey"/>
    </visual>
    <collision name="wrist_housing">
      <origin xyz="0.0 0.0 0.02" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.06" length="0.15"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.0 0.02" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.008325" ixy="0" ixz="0" iyy="0.008325" iyz="0" izz="0.0054"/>
    </inertial>
  </link>

  <link name="link_6">
    <visual name="flange">
      <origin xyz="0.0 0.0 0.01" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
      <material name="flange_metal"/>
    </visual>
    <collision name="flange">
      <origin xyz="0.0 0.0 0.01" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="0.045" length="0.02"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0.0 0.0 0.01" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00027" ixy="0" ixz="0" iyy="0.00027" iyz="0" izz="0.000506"/>
    </inertial>
  </link>

  <link name="tool0"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="1000.0" velocity="3.67"/>
  </joint>

  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0.0 0.0 0.785" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5707963267948966" upper="2.705260340591211" effort="1000.0" velocity="3.67"/>
  </joint>

  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0.0 0.67 0.0" rpy="0.0 0.0 1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="3.3161255787892263" effort="500.0" velocity="3.67"/>
  </joint>

  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="60.0" velocity="7.33"/>
  </joint>

  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0.0 0.0 0.95" rpy="1.5707963267948966 0.0 0.0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.356194490192345" upper="2.356194490192345" effort="60.0" velocity="7.33"/>
  </joint>

  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0.0 0.0 0.09" rpy="1.5707963267948966 0.0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="30.0" velocity="10.47"/>
  </joint>

  <joint name="flange" type="fixed">
    <parent link="link_6"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
</robot>
