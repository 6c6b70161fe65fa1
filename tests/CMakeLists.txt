find_package(GTest REQUIRED)
include(GoogleTest)

# Each test links the module it tests (plus, where a test needs rendered images as ground truth,
# the simulator as a test helper); only the CLI and app tests link the app.
# Every test carries one ctest label (README, "Tests"): `unit` (one function or module on
# hand-made or rendered input, seconds at most), `closed_loop` (one mission in the simulator),
# `campaign` (the same missions again: other seeds, the same run twice), `cli`, `install` and
# `fleet` (mmh serve on a real MQTT broker).
# The sanitizer build runs `unit` and a fixed sample of short `closed_loop` runs
# (scripts/sanitize.sh); the main build runs everything.
# SERIAL: the binary's tests run alone (ctest -j runs nothing beside them: they pace processes
# on the wall clock).
function(mmh_test name)
  cmake_parse_arguments(T "SERIAL" "LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MMH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  mmh_warnings(${name})
  if(T_SERIAL)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${T_LABEL} RUN_SERIAL TRUE)
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${T_LABEL})
  endif()
endfunction()

mmh_test(common_test
  SOURCES common/config_test.cpp common/geometry_test.cpp common/camera_model_test.cpp
          common/clock_test.cpp
  LIBS mmh::common)
mmh_test(perception_test
  SOURCES perception/hsi_test.cpp perception/blobs_test.cpp perception/ground_projection_test.cpp
          perception/landmarks_test.cpp perception/obstacles_test.cpp perception/real_photos_test.cpp
          perception/mark_robustness_test.cpp perception/docking_mark_test.cpp perception/quadrangle_test.cpp perception/pixel_classes_test.cpp
          perception/self_mask_test.cpp
  LIBS mmh::perception mmh::sim mmh::scenario)
mmh_test(drivers_test SOURCES drivers/arm_test.cpp drivers/cameras_test.cpp LIBS mmh::drivers)
mmh_test(sim_test SOURCES sim/simulator_test.cpp sim/observer_test.cpp sim/renderer_test.cpp
          sim/plant_test.cpp sim/faults_test.cpp
  LIBS mmh::sim)
mmh_test(navigation_test
  SOURCES navigation/steering_test.cpp navigation/path_tracker_test.cpp navigation/path_curve_test.cpp navigation/polar_histogram_test.cpp navigation/avoidance_test.cpp navigation/avoidance_controller_test.cpp
          navigation/station_approach_test.cpp navigation/docking_test.cpp navigation/site_test.cpp
          navigation/protective_field_test.cpp
  LIBS mmh::navigation)
mmh_test(mission_test SOURCES mission/plan_test.cpp mission/robot_loop_test.cpp mission/config_defaults_test.cpp mission/gaze_test.cpp mission/detour_collision_test.cpp
  LIBS mmh::mission)
mmh_test(fleet_test SOURCES fleet/order_book_test.cpp fleet/messages_test.cpp LIBS mmh::fleet)
find_package(CycloneDDS REQUIRED)
mmh_test(ros2_test SOURCES ros2/ros2_publisher_test.cpp ros2/dds_drivers_test.cpp
  LIBS mmh::ros2 CycloneDDS::ddsc)
target_include_directories(ros2_test PRIVATE ${PROJECT_BINARY_DIR}/ros2)
mmh_test(mapping_test SOURCES mapping/obstacle_map_test.cpp LIBS mmh::mapping mmh_pcl mmh_octomap yaml-cpp)
mmh_test(manipulation_test SOURCES manipulation/camera_motion_test.cpp manipulation/neural_fuzzy_test.cpp manipulation/ibvs_test.cpp manipulation/visual_servo_test.cpp manipulation/stages_test.cpp LIBS mmh::manipulation mmh::perception mmh::common)
mmh_test(campaign_test SOURCES scenarios/campaign_test.cpp scenarios/faults_profile_test.cpp
  LIBS mmh::scenario)
mmh_test(scenario_test LABEL closed_loop
  SOURCES scenarios/scenario_test.cpp scenarios/map_test.cpp scenarios/dock_test.cpp
          scenarios/pick_test.cpp scenarios/transfer_test.cpp
  LIBS mmh::scenario)
mmh_test(agv_test LABEL closed_loop SOURCES fleet/agv_test.cpp LIBS mmh::fleet mmh::scenario)
# The robot on a real MQTT broker (mosquitto, installed by scripts/install_deps.sh --tests):
# `mmh serve` processes and this test as their fleet manager.
find_program(MMH_MOSQUITTO mosquitto PATHS /usr/sbin REQUIRED)
find_package(PahoMqttCpp REQUIRED)
mmh_test(serve_test LABEL fleet SOURCES fleet/serve_test.cpp
  LIBS mmh::fleet mmh::ros2 PahoMqttCpp::paho-mqttpp3 CycloneDDS::ddsc)
target_include_directories(serve_test PRIVATE ${PROJECT_BINARY_DIR}/ros2)
target_compile_definitions(serve_test PRIVATE MMH_BINARY="$<TARGET_FILE:mmh>" MMH_MOSQUITTO="${MMH_MOSQUITTO}")
add_dependencies(serve_test mmh)
# The default mission over DDS: `mmh sim-robot` and `mmh drive` (two processes, lock-step).
mmh_test(dds_mission_test SERIAL LABEL closed_loop SOURCES ros2/dds_mission_test.cpp
  LIBS mmh::ros2 CycloneDDS::ddsc nlohmann_json::nlohmann_json)
target_include_directories(dds_mission_test PRIVATE ${PROJECT_BINARY_DIR}/ros2)
target_compile_definitions(dds_mission_test PRIVATE MMH_BINARY="$<TARGET_FILE:mmh>")
add_dependencies(dds_mission_test mmh)
mmh_test(sweep_test LABEL campaign SOURCES scenarios/sweep_test.cpp LIBS mmh::scenario)
mmh_test(app_test SOURCES app/perceive_test.cpp app/hardware_file_test.cpp app/campaign_plot_test.cpp LIBS mmh_app mmh::sim)

add_test(NAME cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh
                                    $<TARGET_FILE:mmh> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli_bad_input PROPERTIES LABELS cli)

add_test(NAME install_consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh
                                       ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consumer PROPERTIES LABELS install)
add_test(NAME onboard_isolation COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/isolation/onboard_test.sh
                                        ${PROJECT_SOURCE_DIR})
set_tests_properties(onboard_isolation PROPERTIES LABELS unit)
