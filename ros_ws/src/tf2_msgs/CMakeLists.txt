# tf2_msgs' TFMessage, built from its definition (ros2/geometry2, tf2_msgs/msg/TFMessage.msg)
# because no ros-jazzy-tf2-msgs wheel exists. On a real Jazzy installation the system's tf2_msgs
# is the same type (same definition, same type hash) and this package is not built.
cmake_minimum_required(VERSION 3.8)
project(tf2_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(geometry_msgs REQUIRED)

# Only the C and Python code rclpy needs, not the C++ code: the project's set-up builds with it
# on (a third quicker); a colcon build on a ROS 2 installation leaves it off and gets them all.
option(SOCCER_C_AND_PYTHON_ONLY "Generate no C++ code for these interfaces" OFF)
if(SOCCER_C_AND_PYTHON_ONLY)
  list(FILTER AMENT_EXTENSIONS_rosidl_generate_idl_interfaces EXCLUDE REGEX "_cpp:")
endif()

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/TFMessage.msg"
  DEPENDENCIES geometry_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
