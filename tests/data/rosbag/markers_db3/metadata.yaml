rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 72000000
  files:
  - duration:
      nanoseconds: 72000000
    message_count: 24
    path: markers_db3.db3
    starting_time:
      nanoseconds_since_epoch: 1700000000000000000
  message_count: 24
  relative_file_paths:
  - markers_db3.db3
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  storage_identifier: sqlite3
  topics_with_message_count:
  - message_count: 8
    topic_metadata:
      name: /markers
      offered_qos_profiles: []
      serialization_format: cdr
      type: mocap4r2_msgs/msg/Markers
      type_description_hash: 
        RIHS01_36a59e85fa0dcebed1f0a91d748ca17e259b187f779e725af5c6701e8a03054a
  - message_count: 8
    topic_metadata:
      name: /marker_array
      offered_qos_profiles: []
      serialization_format: cdr
      type: visualization_msgs/msg/MarkerArray
      type_description_hash: 
        RIHS01_86cb8800b6fb05b5eff1abd7a56f62a5641d3ae9a1c29e78e67e704f1d067dcf
  - message_count: 8
    topic_metadata:
      name: /big_endian/point
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PointStamped
      type_description_hash: 
        RIHS01_4c0296af86e01e562e9e0405d138a01537247580076c58ea38d7923ac1045897
  version: 9
