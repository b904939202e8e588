#!/usr/bin/env bash
# The main job: set up (scripts/setup.sh installs what is missing and builds), then the whole
# pipeline on Pendulum-v1 with its defaults: a SAC teacher, a distilled SBQ student, Verilog
# for the iCE40 UP5K, verify, yosys + nextpnr, RTL co-simulation over seeds 0..999 and the
# report (docs/tutorial.md). About 2.5 minutes on 2 cores once built; a second run is cached.
#   scripts/main.sh [DIR] [more `shiftlaw run` flags]      (DIR defaults to out/pendulum)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out=${1:-out/pendulum}
shift || true
build/shiftlaw run --env pendulum --out "$out" "$@"
