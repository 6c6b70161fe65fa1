add_library(mmh_app STATIC mmh/scenario.cpp mmh/mission.cpp mmh/report.cpp mmh/perceive.cpp)
target_include_directories(mmh_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/mmh)
target_link_libraries(mmh_app PUBLIC mmh::perception mmh::navigation mmh::drivers
                                     nlohmann_json::nlohmann_json)
mmh_warnings(mmh_app)

add_executable(mmh mmh/main.cpp)
target_link_libraries(mmh PRIVATE mmh_app CLI11::CLI11)
target_compile_definitions(mmh PRIVATE MMH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
mmh_warnings(mmh)
set_target_properties(mmh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
