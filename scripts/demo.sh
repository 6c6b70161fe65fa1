#!/usr/bin/env bash
# The front door: install dependencies, build, run the default mission in the simulator, print its report.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install_deps.sh
bash scripts/build.sh
./build/mmh run config/scenarios/transfer_turn90.yaml --out out/transfer_turn90 "$@"
