mmh_module(manipulation
  SOURCES src/camera_motion.cpp src/neural_fuzzy.cpp src/ibvs.cpp src/visual_servo.cpp src/stages.cpp
  PUBLIC_DEPS mmh::common mmh::drivers Eigen3::Eigen)
