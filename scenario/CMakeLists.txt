# Scenario files, the closed-loop run and campaigns: a scenario's world, plant and faults for the
# simulator, its task read as the robot reads it (mission::readTask), the simulator's drivers
# handed to the mission's executor, graded in ground truth. Its own target: neither the onboard
# modules nor mmh::sim depend on it.
mmh_module(scenario
  SOURCES src/scenario.cpp src/run.cpp src/campaign.cpp src/faults.cpp
  PUBLIC_DEPS mmh::sim mmh::mission
  PRIVATE_DEPS Threads::Threads)
