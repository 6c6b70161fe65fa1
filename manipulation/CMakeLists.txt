mmh_module(manipulation
  SOURCES src/camera_motion.cpp
  PUBLIC_DEPS Eigen3::Eigen)
