rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 1000000000
  files:
  - duration:
      nanoseconds: 1000000000
    message_count: 2
    path: trajectory_path.db3
    starting_time:
      nanoseconds_since_epoch: 1700000010000000000
  message_count: 2
  relative_file_paths:
  - trajectory_path.db3
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1700000010000000000
  storage_identifier: sqlite3
  topics_with_message_count:
  - message_count: 2
    topic_metadata:
      name: /trajectory_path
      offered_qos_profiles: []
      serialization_format: cdr
      type: nav_msgs/msg/Path
      type_description_hash: 
        RIHS01_1957a5bb3cee5da65c4e52e52b65a93df227efce4c20f8458b36e73066ca334b
  version: 9
