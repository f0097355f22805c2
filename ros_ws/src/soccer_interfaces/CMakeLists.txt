cmake_minimum_required(VERSION 3.8)
project(soccer_interfaces)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)
find_package(builtin_interfaces REQUIRED)

# Only the C and Python code rclpy needs, not the C++ code: the project's set-up builds with it
# on (a third quicker); a colcon build on a ROS 2 installation leaves it off and gets them all.
option(SOCCER_C_AND_PYTHON_ONLY "Generate no C++ code for these interfaces" OFF)
if(SOCCER_C_AND_PYTHON_ONLY)
  list(FILTER AMENT_EXTENSIONS_rosidl_generate_idl_interfaces EXCLUDE REGEX "_cpp:")
endif()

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
