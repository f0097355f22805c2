<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>soccer_bringup</name>
  <version>0.1.0</version>
  <description>
    Bringing the soccer agent's graph up: the graph's description, the launcher and launch
    file, the demo, the benchmarks of the graph and of recording it, and drawing a bag.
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
  <exec_depend>soccer_ros2cli</exec_depend>
  <exec_depend>soccer_rosbag2</exec_depend>
  <test_depend>python3-pytest</test_depend>

  <export>
    <build_type>ament_python</build_type>
  </export>
</package>
