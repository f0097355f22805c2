<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>soccer_rosbag2</name>
  <version>0.1.0</version>
  <description>
    rosbag2 MCAP bags in plain Python: reader, writer, recorder, player, metadata.yaml, and the
    ros2 bag record, play and info verbs, which it adds to soccer_ros2cli's ros2 command.
  </description>
  <maintainer email="soccer-agent@example.com">Soccer agent developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>builtin_interfaces</exec_depend>
  <exec_depend>rosgraph_msgs</exec_depend>
  <exec_depend>service_msgs</exec_depend>
  <exec_depend>soccer_ros2cli</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
