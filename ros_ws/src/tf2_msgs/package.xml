<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>tf2_msgs</name>
  <version>0.36.0</version>
  <description>
    tf2_msgs/msg/TFMessage (the message of /tf and /tf_static), built in the workspace from
    tf2_msgs' own definition because ROS 2 Jazzy's tf2_msgs has no PyPI wheel. Only TFMessage is
    built: it is all the graph publishes.
  </description>
  <maintainer email="soccer-agent@example.com">Soccer agent developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>

  <depend>geometry_msgs</depend>

  <exec_depend>rosidl_default_runtime</exec_depend>

  <member_of_group>rosidl_interface_packages</member_of_group>

  <export>
    <build_type>ament_cmake</build_type>
  </export>
</package>
