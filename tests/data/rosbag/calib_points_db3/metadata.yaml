rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 19200000000
  files:
  - duration:
      nanoseconds: 19200000000
    message_count: 1921
    path: calib_points_db3.db3
    starting_time:
      nanoseconds_since_epoch: 1699999999963000000
  message_count: 1921
  relative_file_paths:
  - calib_points_db3.db3
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1699999999963000000
  storage_identifier: sqlite3
  topics_with_message_count:
  - message_count: 0
    topic_metadata:
      name: /mocap/lost
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PointStamped
      type_description_hash: 
        RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897
  - message_count: 481
    topic_metadata:
      name: /joint_states
      offered_qos_profiles: []
      serialization_format: cdr
      type: sensor_msgs/msg/JointState
      type_description_hash: 
        RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e
  - message_count: 480
    topic_metadata:
      name: /mocap/m1
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PointStamped
      type_description_hash: 
        RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897
  - message_count: 480
    topic_metadata:
      name: /mocap/m2
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PointStamped
      type_description_hash: 
        RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897
  - message_count: 480
    topic_metadata:
      name: /mocap/m3
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PointStamped
      type_description_hash: 
        RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897
  version: 9
