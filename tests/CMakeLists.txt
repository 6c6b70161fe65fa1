find_package(GTest REQUIRED)
include(GoogleTest)

function(mmh_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mmh_app GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE MMH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  mmh_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

mmh_test(common_test common/config_test.cpp common/geometry_test.cpp)
mmh_test(perception_test perception/hsi_test.cpp perception/blobs_test.cpp
         perception/ground_projection_test.cpp perception/landmarks_test.cpp)
mmh_test(drivers_test drivers/arm_test.cpp drivers/simulator_test.cpp drivers/cameras_test.cpp)
mmh_test(navigation_test navigation/steering_test.cpp navigation/path_follower_test.cpp)
mmh_test(scenario_test scenarios/scenario_test.cpp)
mmh_test(app_test app/perceive_test.cpp)

add_test(NAME cli_bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/cli_test.sh
                                    $<TARGET_FILE:mmh> ${PROJECT_SOURCE_DIR})

mmh_test(mapping_test mapping/obstacle_map_test.cpp)
target_link_libraries(mapping_test PRIVATE mmh::mapping mmh_pcl mmh_octomap)
mmh_test(manipulation_test manipulation/camera_motion_test.cpp)
target_link_libraries(manipulation_test PRIVATE mmh::manipulation)
