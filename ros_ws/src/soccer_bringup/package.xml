<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>soccer_bringup</name>
  <version>0.1.0</version>
  <description>
    Bringing the soccer agent's graph up: the demo, launchers, configurations, and the
    project's own subset of the ros2 command for machines whose ROS 2 comes from PyPI wheels.
  </description>
  <maintainer email="soccer-agent@example.com">Soccer agent developers</maintainer>
  <license>Apache-2.0</license>

  <exec_depend>rclpy</exec_depend>
  <exec_depend>ament_index_python</exec_depend>
  <exec_depend>soccer_interfaces</exec_depend>
  <exec_depend>sim_node</exec_depend>
  <exec_depend>worldmodel_node</exec_depend>
  <exec_depend>learner_node</exec_depend>
  <exec_depend>robot_bridge</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
