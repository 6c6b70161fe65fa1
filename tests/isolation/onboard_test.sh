#!/usr/bin/env bash
# The onboard side cannot reach the simulator's plant: no onboard module (what a real robot runs)
# includes a simulator header, links the simulator's library, or reads the plant file.
# Usage: onboard_test.sh SOURCE_DIR
set -u
SRC=$1
fail=0
for m in common perception mapping navigation manipulation mission drivers fleet ros2; do
  if grep -rnE '#include "mmh/sim/' "$SRC/$m"; then
    echo "FAIL $m includes a simulator header"; fail=1
  fi
  if grep -nE 'mmh::sim|mmh_sim|mmh::scenario|mmh_scenario' "$SRC/$m/CMakeLists.txt"; then
    echo "FAIL $m links the simulator"; fail=1
  fi
  if grep -rnE 'plant\.yaml|plant_file|Plant\b' "$SRC/$m"; then
    echo "FAIL $m names the plant"; fail=1
  fi
done
# The simulator is the world, the renderer, the simulated drivers and the observer: it reads no
# robot software (mission, navigation, manipulation, scenarios), so the robot's side and the
# world's stay apart in both directions; scenario files and runs are their own target.
if grep -rnE '#include "mmh/(mission|navigation|manipulation|scenario)/' "$SRC/sim"; then
  echo "FAIL sim includes the robot's software or the scenario runner"; fail=1
fi
if grep -nE 'mmh::(mission|navigation|manipulation|scenario)' "$SRC/sim/CMakeLists.txt"; then
  echo "FAIL sim links the robot's software or the scenario runner"; fail=1
fi
# The simulator's drivers report the nominal model: its arm driver hands out the nominal ArmModel
# and its camera the calibration (tests/sim/plant_test.cpp checks the values).
[ "$fail" -eq 0 ] && echo "ok   onboard modules neither include, link nor read the plant; sim reads no robot software"
exit "$fail"
