mmh_module(mission
  SOURCES src/supervisor.cpp src/robot_config.cpp src/plan.cpp src/gaze.cpp src/joint_history.cpp
          src/robot_loop.cpp src/loop_navigation.cpp src/loop_docking.cpp src/loop_manipulation.cpp
          src/task_file.cpp src/executor.cpp src/dock_teaching.cpp
  PUBLIC_DEPS mmh::drivers mmh::perception mmh::navigation mmh::mapping mmh::manipulation)
