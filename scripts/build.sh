#!/usr/bin/env bash
# Configures and builds mmh (Release, warnings as errors) into build/.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${MMH_BUILD_DIR:-build}
if [ ! -f "$BUILD_DIR/build.ninja" ]; then
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$BUILD_DIR" -j "${MMH_JOBS:-2}"
