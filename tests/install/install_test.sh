#!/usr/bin/env bash
# Installs the build tree into a temporary prefix, then configures, builds and runs an outside
# consumer against it with find_package(mmh). Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
BUILD=$1
SRC=$2
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
cmake --install "$BUILD" --prefix "$TMP/prefix" >/dev/null
test -f "$TMP/prefix/lib/cmake/mmh/mmhConfig.cmake"
test -f "$TMP/prefix/include/mmh/mission/robot_loop.hpp"
# Public headers keep PCL, OctoMap and FCL out.
if grep -rlE '#include <(pcl|octomap|fcl)/' "$TMP/prefix/include/mmh"; then
  echo "FAIL: a public header includes PCL, OctoMap or FCL"
  exit 1
fi
cmake -S "$SRC/tests/install/consumer" -B "$TMP/build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$TMP/prefix" >/dev/null
cmake --build "$TMP/build" >/dev/null
"$TMP/build/consumer"
# The installed binary, run outside any checkout, finds the installed config (not the source
# tree's) and runs a mission from it.
mkdir -p "$TMP/elsewhere"
version=$(cd "$TMP/elsewhere" && "$TMP/prefix/bin/mmh" --version)
grep -qE "^mmh [0-9]+\.[0-9]+\.[0-9]+ \(commit [0-9a-f]+(-dirty)?\), config $TMP/prefix/share/mmh/config$" <<<"$version" ||
  { echo "FAIL: installed mmh --version: $version"; exit 1; }
(cd "$TMP/elsewhere" && "$TMP/prefix/bin/mmh" run "$TMP/prefix/share/mmh/config/scenarios/straight.yaml" \
  --quiet --out out >/dev/null)
grep -q '"commit"' "$TMP/elsewhere/out/summary.json" || { echo "FAIL: summary.json has no commit"; exit 1; }
echo "3 passed, 0 failed"
