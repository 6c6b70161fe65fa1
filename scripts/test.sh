#!/usr/bin/env bash
# Install dependencies, build, check formatting, run every test (ctest: the labels unit,
# closed_loop, campaign, cli and install; README, "Tests"). Prints each part's time.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/timed.sh
timed "install" bash scripts/install_deps.sh --tests
timed "build" bash scripts/build.sh
timed "format check" bash scripts/check_format.sh
timed "ctest (every label)" ctest --test-dir build --output-on-failure -j 2
