<?xml version="1.0"?>
<package format="3">
  <name>visualization_msgs</name>
  <version>5.5.1</version>
  <description>The messages of visualization_msgs that pta_walker uses (Marker MarkerArray MeshFile UVCoordinate), for its tests.</description>
  <maintainer email="pta-walker@example.com">pta_walker developers</maintainer>
  <license>Apache-2.0</license>
  <buildtool_depend>ament_cmake</buildtool_depend>
  <buildtool_depend>rosidl_default_generators</buildtool_depend>
  <depend>builtin_interfaces</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <exec_depend>rosidl_default_runtime</exec_depend>
  <member_of_group>rosidl_interface_packages</member_of_group>
  <export><build_type>ament_cmake</build_type></export>
</package>
