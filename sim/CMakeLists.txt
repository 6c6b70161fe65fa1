# The built-in simulator: the only target that links the world, the renderer and FCL. Algorithm
# modules and the robot loop never link it.
mmh_module(sim
  SOURCES src/world.cpp src/renderer.cpp src/simulator.cpp src/plant.cpp src/observer.cpp
  PUBLIC_DEPS mmh::common mmh::drivers mmh_opencv Eigen3::Eigen
  PRIVATE_DEPS fcl)
# The renderer's row loops vectorise only when float compares and min/max may not trap; they are
# compiled for several instruction sets (mmh/common/simd.hpp), and without contracting a * b + c
# into one rounding where the CPU has FMA, so that every clone renders the same bytes.
set_source_files_properties(src/renderer.cpp PROPERTIES COMPILE_OPTIONS
                            "-fno-trapping-math;-fno-math-errno;-ffp-contract=off")
if(NOT MMH_SIMD_DISPATCH)
  target_compile_definitions(mmh_sim PRIVATE MMH_NO_CLONES)
endif()
