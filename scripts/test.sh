#!/usr/bin/env bash
# Install dependencies, build, check formatting, run every test.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh --tests
bash scripts/build.sh
bash scripts/check_format.sh
ctest --test-dir build --output-on-failure -j 2
