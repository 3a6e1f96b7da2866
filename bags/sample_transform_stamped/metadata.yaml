rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 3000000000
  files:
  - duration:
      nanoseconds: 3000000000
    message_count: 301
    path: sample_transform_stamped.db3
    starting_time:
      nanoseconds_since_epoch: 1700000000002000000
  message_count: 301
  relative_file_paths:
  - sample_transform_stamped.db3
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1700000000002000000
  storage_identifier: sqlite3
  topics_with_message_count:
  - message_count: 301
    topic_metadata:
      name: /mocap/drone
      offered_qos_profiles: []
      serialization_format: cdr
      type: geometry_msgs/msg/TransformStamped
      type_description_hash: 
        RIHS01_0a241f87d04668d94099cbb5ba11691d5ad32c2f29682e4eb5653424bd275206
  version: 9
