# libFuzzer harnesses (clang, MMH_BUILD_FUZZERS=ON; run by scripts/sanitize.sh).
function(mmh_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE MMH_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config")
  mmh_warnings(${name})
endfunction()

mmh_fuzzer(fuzz_config mmh::scenario)
mmh_fuzzer(fuzz_perceive mmh_app)
mmh_fuzzer(fuzz_map mmh::mapping)
