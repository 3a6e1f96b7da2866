rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 16000000000
  files:
  - duration:
      nanoseconds: 16000000000
    message_count: 161
    path: sample_pose_with_covariance.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000002000000
  message_count: 161
  relative_file_paths:
  - sample_pose_with_covariance.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1700000000002000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 161
    topic_metadata:
      name: /amcl_pose
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/PoseWithCovarianceStamped
      type_description_hash: 
        RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e
  version: 9
