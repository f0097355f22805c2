<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>robot_bridge</name>
  <version>0.1.0</version>
  <description>Bridge between the graph and a real robot over UDP, and a robot emulator speaking the same protocol.</description>
  <maintainer email="soccer-agent@example.com">Soccer agent developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <exec_depend>soccer_interfaces</exec_depend>
  <exec_depend>worldmodel_node</exec_depend>
  <exec_depend>sim_node</exec_depend>

  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
