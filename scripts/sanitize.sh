#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (clang, build-asan/),
# then each libFuzzer harness for a bounded time on its seed corpus under tests/fuzz/corpus/.
#   FUZZ_SECONDS=600 bash scripts/sanitize.sh   # a longer fuzzing run
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh --tests  # clang, its sanitizer and fuzzer runtimes, the test data
BUILD_DIR=${MMH_ASAN_BUILD_DIR:-build-asan}
FUZZ_SECONDS=${FUZZ_SECONDS:-30}
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  CC=clang CXX=clang++ cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g" -DMMH_BUILD_BENCHMARKS=OFF -DMMH_BUILD_FUZZERS=ON \
    >/dev/null
fi
cmake --build "$BUILD_DIR" -j "${MMH_JOBS:-2}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The installed-tree consumer is built by the system compiler without sanitizers: it runs in the
# main build. The repeated closed-loop runs (the seed sweeps, the campaign's same-table-whatever-
# the-jobs check, the obstacles_light scenario) go through the same code as the runs kept, at 5-10x
# the time under the sanitizers: they run in the main build only. So do the closed-loop docking
# and pick runs (the docking controller, the mark measurement, the servo and its features have
# their own tests, which run here).
ctest --test-dir "$BUILD_DIR" --output-on-failure -j 2 \
  -E 'install_consumer|SeedSweep|SameSeedsGiveTheSameTable|obstacles_light|ObstacleScenario|ObstacleScenarios|ThePapersRays|CurveScenario.*(sparse|tight|r15)|DockScenario\.|DockScenarios\.(TheFirst|TheCamera|ARunTwice)|PickScenario\.(TheFuzzy|OnADrawn|AFaceOut|TheDefaultMission)'
# OpenCV reads its decoder size limit once, at load time: a header claiming a huge image is then
# refused instead of allocated.
export OPENCV_IO_MAX_IMAGE_PIXELS=16777216
for f in fuzz_config fuzz_perceive fuzz_map; do
  work=$(mktemp -d)
  echo "mmh: fuzzing $f for ${FUZZ_SECONDS} s"
  "$BUILD_DIR/tests/fuzz/$f" -max_total_time="$FUZZ_SECONDS" -rss_limit_mb=4096 -malloc_limit_mb=4096 -timeout=20 \
    -print_final_stats=1 -artifact_prefix="$work/" "$work" "tests/fuzz/corpus/${f#fuzz_}" \
    2>"$work/log" || { tail -60 "$work/log"; echo "mmh: $f failed; crash input in $work"; exit 1; }
  grep -E "stat::number_of_executed_units|cov:" "$work/log" | tail -2
  rm -rf "$work"
done
