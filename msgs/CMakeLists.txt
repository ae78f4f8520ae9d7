cmake_minimum_required(VERSION 3.8)
project(contour_grouping_msgs)

find_package(ament_cmake REQUIRED)
find_package(rosidl_default_generators REQUIRED)
find_package(std_msgs REQUIRED)

# The .msg files are the single source of truth; the Rust types in src/interfaces/ are checked
# against them by a unit test.
rosidl_generate_interfaces(${PROJECT_NAME}
  "msg/ContourSegment.msg"
  "msg/SkeletonPoint.msg"
  "msg/ContourDetection.msg"
  "msg/ContourArray.msg"
  DEPENDENCIES std_msgs
)

ament_export_dependencies(rosidl_default_runtime)
ament_package()
