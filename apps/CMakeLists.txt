set(mmh_version_cpp ${CMAKE_CURRENT_BINARY_DIR}/generated/mmh_version.cpp)
add_custom_target(mmh_version
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${mmh_version_cpp}
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${mmh_version_cpp}
  COMMENT "mmh version and commit")
add_library(mmh_app STATIC mmh/report.cpp mmh/perceive.cpp mmh/campaign_report.cpp mmh/campaign_plot.cpp mmh/map_tool.cpp mmh/serve.cpp
                           mmh/robot_link.cpp mmh/ros2_glue.cpp
                           ${mmh_version_cpp})
add_dependencies(mmh_app mmh_version)
target_include_directories(mmh_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/mmh)
target_link_libraries(mmh_app PUBLIC mmh::scenario mmh::fleet mmh::ros2 nlohmann_json::nlohmann_json)
mmh_warnings(mmh_app)

add_executable(mmh mmh/main.cpp)
target_link_libraries(mmh PRIVATE mmh_app CLI11::CLI11)
# The config the binary falls back on: the installed share/mmh/config beside it first (found at
# run time), then the source tree's it was built from.
target_compile_definitions(mmh PRIVATE MMH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config"
                                       MMH_INSTALL_DATADIR="${CMAKE_INSTALL_DATADIR}"
                                       MMH_INSTALL_BINDIR="${CMAKE_INSTALL_BINDIR}")
mmh_warnings(mmh)
set_target_properties(mmh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
