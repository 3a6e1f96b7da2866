rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 16000000000
  files:
  - duration:
      nanoseconds: 16000000000
    message_count: 78
    path: odometry_5hz.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000000000000
  message_count: 78
  relative_file_paths:
  - odometry_5hz.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 78
    topic_metadata:
      name: /trajectory
      offered_qos_profiles: []
      serialization_format: cdr
      type: nav_msgs/msg/Odometry
      type_description_hash: 
        RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0
  version: 9
