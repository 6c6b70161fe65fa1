#!/usr/bin/env bash
# The unit tests and a fixed sample of short closed-loop runs under AddressSanitizer +
# UndefinedBehaviorSanitizer (clang, build-asan/), then each libFuzzer harness for a bounded time
# on its seed corpus under tests/fuzz/corpus/. Prints each part's time.
#   FUZZ_SECONDS=600 bash scripts/sanitize.sh   # a longer fuzzing run
#   FUZZ_SEED=7 bash scripts/sanitize.sh        # another mutation sequence (default 1: CI repeats)
#   MMH_ASAN_ALL=1 bash scripts/sanitize.sh     # every closed-loop test too (hours on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/timed.sh
timed "install" bash scripts/install_deps.sh --tests  # clang, its sanitizer and fuzzer runtimes
BUILD_DIR=${MMH_ASAN_BUILD_DIR:-build-asan}
FUZZ_SECONDS=${FUZZ_SECONDS:-30}
FUZZ_SEED=${FUZZ_SEED:-1}
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  # Line tables are all a sanitizer's report needs, and compile far faster than full -g.
  CC=clang CXX=clang++ cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -gline-tables-only" -DMMH_BUILD_BENCHMARKS=OFF \
    -DMMH_BUILD_FUZZERS=ON >/dev/null
fi
timed "sanitizer build" cmake --build "$BUILD_DIR" -j "${MMH_JOBS:-2}"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
# The unit tests, then a fixed sample of closed-loop runs: one short mission (straight: the whole
# driving loop, perception, map, tracker, supervisor) and the scenario loaders' refusals and the
# teaching. The other closed-loop runs, the campaigns (seed sweeps, the same run twice), the CLI
# contract and the installed-tree consumer run in the main build only (scripts/test.sh): under
# the sanitizers a mission takes 30-80x its time (straight 114 s, obstacle_on_path 280 s, the pick
# 750 s here), and the behaviours they add (avoidance, docking, the servo) have their own unit
# tests on hand-made inputs and fake drivers, which run here.
SAMPLE='"straight"|TheTaughtView|Scenario\.(LoadingIsStrict|AGoalRing)|ShippedScenarios'
SAMPLE+='|InputErrorNaming'
timed "sanitizer unit tests" ctest --test-dir "$BUILD_DIR" --output-on-failure -j 2 -L '^unit$'
if [ "${MMH_ASAN_ALL:-0}" = 1 ]; then
  timed "sanitizer closed-loop tests (all)" ctest --test-dir "$BUILD_DIR" --output-on-failure \
    -j 2 -L '^closed_loop$'
else
  timed "sanitizer closed-loop sample" ctest --test-dir "$BUILD_DIR" --output-on-failure -j 2 \
    -L '^closed_loop$' -R "$SAMPLE"
fi
# OpenCV reads its decoder size limit once, at load time: a header claiming a huge image is then
# refused instead of allocated.
export OPENCV_IO_MAX_IMAGE_PIXELS=16777216
fuzz_start=$(date +%s)
for f in fuzz_config fuzz_perceive fuzz_map; do
  work=$(mktemp -d)
  echo "mmh: fuzzing $f for ${FUZZ_SECONDS} s, seed ${FUZZ_SEED}"
  "$BUILD_DIR/tests/fuzz/$f" -seed="$FUZZ_SEED" -max_total_time="$FUZZ_SECONDS" -rss_limit_mb=4096 -malloc_limit_mb=4096 -timeout=20 \
    -print_final_stats=1 -artifact_prefix="$work/" "$work" "tests/fuzz/corpus/${f#fuzz_}" \
    2>"$work/log" || { tail -60 "$work/log"; echo "mmh: $f failed; crash input in $work"; exit 1; }
  grep -E "stat::number_of_executed_units|cov:" "$work/log" | tail -2
  rm -rf "$work"
done
echo "mmh: fuzzing took $(($(date +%s) - fuzz_start)) s"
