<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>soccer_ros2cli</name>
  <version>0.1.0</version>
  <description>
    A subset of the ros2 command (run, pkg, node, topic, service, param, interface; other
    packages add commands such as bag) with ros2cli's syntax and output, for machines whose
    ROS 2 comes from PyPI wheels, and a Fast DDS profile for quick discovery on loopback.
  </description>
  <maintainer email="soccer-agent@example.com">Soccer agent developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>rcl_interfaces</exec_depend>
  <!-- interface show reads definitions as ros2interface does; echo names types as rosidl does -->
  <exec_depend>rosidl_adapter</exec_depend>
  <exec_depend>rosidl_parser</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
