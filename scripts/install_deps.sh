#!/usr/bin/env bash
# Installs the Debian 12 packages mmh builds and tests with. Idempotent: silent when all are present.
# --tests also installs the test data: opencv-doc's sample photographs (the real photos that must
# show no marks, tests/perception/real_photos_test.cpp) and GNU parallel (the sharded campaign's
# test, tests/cli/cli_test.sh) and check_urdf (liburdfdom-tools, the shipped URDF's check).
set -euo pipefail
# libpaho-mqtt-dev: the C client's headers and CMake module that PahoMqttCpp's config needs;
# libpaho-mqttpp-dev does not depend on it.
PKGS=(build-essential cmake ninja-build ccache pkg-config clang-format
  libeigen3-dev libopencv-dev libpcl-dev liboctomap-dev libfcl-dev liborocos-kdl-dev liburdfdom-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev libpaho-mqtt-dev libpaho-mqttpp-dev libvalijson-dev
  cyclonedds-dev cyclonedds-tools
  libgtest-dev libgmock-dev libbenchmark-dev
  clang libclang-rt-14-dev)  # the sanitizer build and the libFuzzer harnesses (scripts/sanitize.sh)
[ "${1:-}" = "--tests" ] && PKGS+=(opencv-doc parallel liburdfdom-tools mosquitto mosquitto-clients)
missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "mmh: installing ${missing[*]}" >&2
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
