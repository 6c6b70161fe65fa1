mmh_module(drivers
  SOURCES src/arm.cpp src/base.cpp src/cameras.cpp
  PUBLIC_DEPS mmh::common mmh_opencv Eigen3::Eigen
  PRIVATE_DEPS mmh_kdl mmh_urdf)
