mmh_module(navigation
  SOURCES src/steering.cpp src/path_follower.cpp
  PUBLIC_DEPS mmh::common Eigen3::Eigen)
