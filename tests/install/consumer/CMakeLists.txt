# A project outside mmh's tree that uses an installed mmh through find_package.
cmake_minimum_required(VERSION 3.22)
project(mmh_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(mmh 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mmh::mission mmh::mapping)
target_compile_definitions(consumer PRIVATE MMH_CONFIG_DIR="${mmh_CONFIG_DIR}")
