mmh_module(common
  SOURCES src/config.cpp src/geometry.cpp src/camera_model.cpp src/io.cpp src/image_io.cpp
          src/clock.cpp
  PUBLIC_DEPS yaml-cpp Eigen3::Eigen mmh_opencv)
