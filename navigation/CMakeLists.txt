mmh_module(navigation
  SOURCES src/steering.cpp src/path_curve.cpp src/path_tracker.cpp src/polar_histogram.cpp src/avoidance.cpp src/avoidance_controller.cpp src/site.cpp src/station_approach.cpp src/docking.cpp src/protective_field.cpp
          src/navigation_config.cpp
  PUBLIC_DEPS mmh::common mmh::mapping Eigen3::Eigen)
