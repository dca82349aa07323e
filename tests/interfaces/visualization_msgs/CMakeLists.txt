cmake_minimum_required(VERSION 3.20)
project(visualization_msgs)

# The subset of the ROS 2 package visualization_msgs that pta_walker publishes, built from its .msg
# definitions for the tests (there is no Python wheel of it). Same fields as the ROS 2
# Kilted package, so the same type hash (tests/python/test_type_hash.py checks it).
find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(builtin_interfaces REQUIRED)
find_package(std_msgs REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(sensor_msgs REQUIRED)

rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/Marker.msg"
  "msg/MarkerArray.msg"
  "msg/MeshFile.msg"
  "msg/UVCoordinate.msg"
  DEPENDENCIES builtin_interfaces std_msgs geometry_msgs sensor_msgs
)
include(${CMAKE_CURRENT_SOURCE_DIR}/../fix_wheel_py_includes.cmake)
ament_export_dependencies(rosidl_default_runtime)
ament_package()
