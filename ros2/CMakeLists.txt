# ROS 2 over DDS without ROS: ROS 2's message layouts as IDL (idl/ros2_msgs.idl, compiled by
# Cyclone DDS's idlc at build time) and a publisher of the robot's topics (rt/odom, rt/tf, ...).
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET mmh_ros2_msgs FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/ros2_msgs.idl
              DEFAULT_EXTENSIBILITY final)
# The generated C goes into the library itself (idlc's target is an interface of build-tree
# sources, which an installed library cannot name).
get_target_property(mmh_ros2_msgs_sources mmh_ros2_msgs INTERFACE_SOURCES)
mmh_module(ros2
  SOURCES src/publisher.cpp ${mmh_ros2_msgs_sources}
  PUBLIC_DEPS mmh::common Eigen3::Eigen
  PRIVATE_DEPS CycloneDDS::ddsc)
target_include_directories(mmh_ros2 PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
set_source_files_properties(${mmh_ros2_msgs_sources} PROPERTIES COMPILE_OPTIONS "-w")
