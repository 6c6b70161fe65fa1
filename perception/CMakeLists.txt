mmh_module(perception
  SOURCES src/bit_mask.cpp src/hsi.cpp src/blobs.cpp src/ground_projection.cpp src/landmarks.cpp src/floor_model.cpp src/obstacles.cpp src/docking_mark.cpp src/quadrangle.cpp src/pixel_classes.cpp src/self_mask.cpp
  PUBLIC_DEPS mmh::common mmh_opencv Eigen3::Eigen)
if(NOT MMH_SIMD_DISPATCH)
  target_compile_definitions(mmh_perception PRIVATE MMH_NO_CLONES)
endif()
