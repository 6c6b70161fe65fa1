cmake_minimum_required(VERSION 3.22)
project(mmh VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
include(GNUInstallDirs)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(MMH_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" ON)
option(MMH_BUILD_TESTS "Build the tests" ON)
option(MMH_BUILD_BENCHMARKS "Build the Google Benchmark targets" ON)
option(MMH_SANITIZE "AddressSanitizer + UndefinedBehaviorSanitizer build (scripts/sanitize.sh)" OFF)
option(MMH_BUILD_FUZZERS "libFuzzer harnesses (clang; implies MMH_SANITIZE)" OFF)
option(MMH_SIMD_DISPATCH
       "Compile the hot perception loops for x86-64-v4, -v3 and baseline, picked at run time" ON)

if(MMH_SANITIZE OR MMH_BUILD_FUZZERS)
  set(mmh_san "-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer")
  if(MMH_BUILD_FUZZERS)
    # Coverage instrumentation of every library, so that libFuzzer sees into the code it drives.
    string(APPEND mmh_san " -fsanitize=fuzzer-no-link")
  endif()
  string(APPEND CMAKE_CXX_FLAGS " ${mmh_san}")
  string(APPEND CMAKE_C_FLAGS " ${mmh_san}")
  string(APPEND CMAKE_EXE_LINKER_FLAGS " -fsanitize=address,undefined")
endif()

# Every dependency is a Debian 12 package (scripts/install_deps.sh).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio calib3d)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fcl REQUIRED)
find_package(orocos_kdl REQUIRED)
find_package(octomap REQUIRED)
find_package(urdfdom REQUIRED)
# VTK (pulled in by PCL io) names MPI::MPI_C in its link interface.
find_package(MPI QUIET COMPONENTS C)
find_package(PCL 1.12 REQUIRED COMPONENTS common io filters)
find_package(Threads REQUIRED)

# Third-party libraries that only export variables get wrapped in imported targets with SYSTEM
# includes, so that their headers never trip -Werror.
add_library(mmh_kdl INTERFACE)
target_include_directories(mmh_kdl SYSTEM INTERFACE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(mmh_kdl INTERFACE ${orocos_kdl_LIBRARIES} Eigen3::Eigen)
add_library(mmh_urdf INTERFACE)
target_include_directories(mmh_urdf SYSTEM INTERFACE ${urdfdom_INCLUDE_DIRS})
target_link_libraries(mmh_urdf INTERFACE ${urdfdom_LIBRARIES})
add_library(mmh_octomap INTERFACE)
target_include_directories(mmh_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(mmh_octomap INTERFACE ${OCTOMAP_LIBRARIES})
add_library(mmh_pcl INTERFACE)
target_include_directories(mmh_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
target_link_libraries(mmh_pcl INTERFACE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES} ${PCL_FILTERS_LIBRARIES})
target_compile_definitions(mmh_pcl INTERFACE ${PCL_DEFINITIONS})
add_library(mmh_opencv INTERFACE)
target_include_directories(mmh_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(mmh_opencv INTERFACE ${OpenCV_LIBS})

foreach(dep kdl octomap pcl opencv)
  set_target_properties(mmh_${dep} PROPERTIES EXPORT_NAME dep_${dep})
endforeach()
set(MMH_INSTALL_TARGETS mmh_kdl mmh_urdf mmh_octomap mmh_pcl mmh_opencv)

# One library per module, exported as mmh::<name>; headers under <module>/include/mmh/<module>/.
function(mmh_library target name)
  add_library(mmh::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(${target} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                              $<INSTALL_INTERFACE:include>)
  set_property(GLOBAL APPEND PROPERTY MMH_LIBRARIES ${target})
  mmh_warnings(${target})
endfunction()

function(mmh_module name)
  cmake_parse_arguments(M "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(mmh_${name} ${M_SOURCES})
  target_link_libraries(mmh_${name} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  mmh_library(mmh_${name} ${name})
  install(DIRECTORY include/ DESTINATION include)
endfunction()

function(mmh_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion)
  if(MMH_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

add_subdirectory(common)
add_subdirectory(perception)
add_subdirectory(drivers)
add_subdirectory(mapping)
add_subdirectory(navigation)
add_subdirectory(manipulation)
add_subdirectory(mission)
add_subdirectory(fleet)
add_subdirectory(ros2)
add_subdirectory(sim)
add_subdirectory(scenario)
add_subdirectory(apps)

# cmake --install: headers, libraries, config/ and mmhConfig.cmake with the exported mmh:: targets.
include(CMakePackageConfigHelpers)
get_property(mmh_libraries GLOBAL PROPERTY MMH_LIBRARIES)
install(TARGETS ${mmh_libraries} ${MMH_INSTALL_TARGETS} EXPORT mmhTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS mmh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT mmhTargets NAMESPACE mmh:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmh)
configure_package_config_file(cmake/mmhConfig.cmake.in ${PROJECT_BINARY_DIR}/mmhConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmh
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/mmhConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/mmhConfig.cmake ${PROJECT_BINARY_DIR}/mmhConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/mmh)
install(DIRECTORY config/ DESTINATION ${CMAKE_INSTALL_DATADIR}/mmh/config)

if(MMH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MMH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(MMH_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
