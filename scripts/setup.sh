#!/usr/bin/env bash
# Installs whatever Debian packages shiftlaw needs and are missing, then configures and builds
# it in ./build. Safe to run again: it does only what is not done yet.
# Usage: scripts/setup.sh [extra cmake args...]
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ninja-build pkg-config clang libclang-rt-14-dev
  verilator yosys nextpnr-ice40 fpga-icestorm fpga-icestorm-chipdb gnuplot-nox
  libeigen3-dev libnlopt-cxx-dev libfmt-dev libcli11-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libgmp-dev libmpfr-dev chromium gappa)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -eq 0 ] || sudo_cmd="sudo"
  $sudo_cmd apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# clang, so that the libFuzzer targets (and their short runs in the test suite) build too.
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ "$@" >/dev/null
fi
echo "setup: building (2 cores take about 10 minutes from scratch)"
cmake --build build -j "$(nproc)"
