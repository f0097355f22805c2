cmake_minimum_required(VERSION 3.8)
project(soccer_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Opponent.msg"
  "msg/WorldModel.msg"
  "msg/WorldState.msg"
  "msg/Command.msg"
  "msg/LearnerStatus.msg"
  "msg/EpisodeSummary.msg"
  "srv/ResetEpisode.srv"
  "srv/SaveCheckpoint.srv"
  DEPENDENCIES std_msgs builtin_interfaces
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
