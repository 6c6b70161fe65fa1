mmh_module(mapping
  SOURCES src/obstacle_map.cpp src/map_file.cpp
  PUBLIC_DEPS mmh::common Eigen3::Eigen
  PRIVATE_DEPS mmh_pcl mmh_octomap mmh_opencv fcl)
