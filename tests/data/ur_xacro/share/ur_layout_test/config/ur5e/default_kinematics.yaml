# A UR5e's nominal joint origins, from its published DH table (d1 0.1625, a2 -0.425,
# a3 -0.3922, d4 0.1333, d5 0.0997, d6 0.0996 m), in the layout of ur_description's
# config/<ur_type>/default_kinematics.yaml. Written for axiscal's tests.
kinematics:
  shoulder:
    x: 0
    y: 0
    z: 0.1625
    roll: 0
    pitch: 0
    yaw: 0
  upper_arm:
    x: 0
    y: 0
    z: 0
    roll: 1.5707963267948966
    pitch: 0
    yaw: 0
  forearm:
    x: -0.425
    y: 0
    z: 0
    roll: 0
    pitch: 0
    yaw: 0
  wrist_1:
    x: -0.3922
    y: 0
    z: 0.1333
    roll: 0
    pitch: 0
    yaw: 0
  wrist_2:
    x: 0
    y: -0.0997
    z: 0
    roll: 1.5707963267948966
    pitch: 0
    yaw: 0
  wrist_3:
    x: 0
    y: 0.0996
    z: 0
    roll: 1.5707963267948966
    pitch: 3.141592653589793
    yaw: 3.141592653589793
  # No controller's checksum: this file describes no particular robot.
  hash: nominal_ur5e_from_dh
