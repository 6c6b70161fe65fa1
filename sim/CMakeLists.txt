# The built-in simulator: the only target that links the world, the renderer and FCL. Algorithm
# modules and the robot loop never link it.
mmh_module(sim
  SOURCES src/world.cpp src/renderer.cpp src/simulator.cpp src/observer.cpp
  PUBLIC_DEPS mmh::common mmh::drivers mmh_opencv Eigen3::Eigen
  PRIVATE_DEPS fcl)
# Scenario files and the closed-loop run: the simulator's drivers handed to the robot loop.
add_library(mmh_scenario src/scenario.cpp src/run.cpp src/campaign.cpp)
target_link_libraries(mmh_scenario PUBLIC mmh::sim mmh::mission PRIVATE Threads::Threads)
mmh_library(mmh_scenario scenario)
