rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 10004650193
  starting_time:
    nanoseconds_since_epoch: 1797107039506723233
  message_count: 404
  topics_with_message_count:
  - topic_metadata:
      name: /world_model
      type: soccer_interfaces/msg/WorldModel
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_8abe8d5b068c8367c080da79ec62e65d19599dc8623a7418e3b2ad64a8ea4bb6
    message_count: 101
  - topic_metadata:
      name: /world_state
      type: soccer_interfaces/msg/WorldState
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_53a28fe756690618e20e00463ea1298edffde84d0799d1e5f32ff5bbf036a00e
    message_count: 101
  - topic_metadata:
      name: /command
      type: soccer_interfaces/msg/Command
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_ddf4a9733be93d5d1420409745f10077d7f0323b6830492d657a3d6d0de8e5e1
    message_count: 101
  - topic_metadata:
      name: /learner_status
      type: soccer_interfaces/msg/LearnerStatus
      serialization_format: cdr
      offered_qos_profiles:
      - history: unknown
        depth: 0
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_aa015602c4c3d40527ebbd774c26654016432a3f2ac4309d0835ed7757ec2450
    message_count: 101
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - sample_0.mcap
  files:
  - path: sample_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1797107039506723233
    duration:
      nanoseconds: 10004650193
    message_count: 404
  custom_data: null
  ros_distro: jazzy
