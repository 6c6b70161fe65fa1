# ROS 2 over DDS without ROS: ROS 2's message layouts as IDL (idl/ros2_msgs.idl, compiled by
# Cyclone DDS's idlc at build time), a publisher of the robot's topics (rt/odom, rt/tf, rt/map,
# ...), the robot's drivers on a ROS 2 robot's topics (DdsRobot) and the robot's side of those
# topics for a simulator or bridge (DdsRobotServer).
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET mmh_ros2_msgs FILES ${CMAKE_CURRENT_SOURCE_DIR}/idl/ros2_msgs.idl
              DEFAULT_EXTENSIBILITY final)
# The generated C goes into the library itself (idlc's target is an interface of build-tree
# sources, which an installed library cannot name).
get_target_property(mmh_ros2_msgs_sources mmh_ros2_msgs INTERFACE_SOURCES)
mmh_module(ros2
  SOURCES src/publisher.cpp src/dds_util.cpp src/dds_robot.cpp src/robot_server.cpp
          ${mmh_ros2_msgs_sources}
  PUBLIC_DEPS mmh::common mmh::drivers mmh::mapping mmh::mission Eigen3::Eigen mmh_opencv
  PRIVATE_DEPS CycloneDDS::ddsc)
target_include_directories(mmh_ros2 PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
set_source_files_properties(${mmh_ros2_msgs_sources} PROPERTIES COMPILE_OPTIONS "-w")
