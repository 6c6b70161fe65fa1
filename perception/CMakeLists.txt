mmh_module(perception
  SOURCES src/hsi.cpp src/blobs.cpp src/ground_projection.cpp src/landmarks.cpp
  PUBLIC_DEPS mmh::common mmh_opencv Eigen3::Eigen)
