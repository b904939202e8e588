#!/usr/bin/env bash
# The main job: set up, then compile the seed thesis's 13-term Pendulum-v1 law (SBQ
# coefficients, error target 0.02) into Verilog + C + reports and prove it with verify.
# (Becomes `shiftlaw run` once the whole pipeline exists.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
out=${1:-out/thesis_xyz}
build/shiftlaw compile examples/thesis_xyz.law --out "$out" --max-error 0.02
build/shiftlaw verify "$out"
echo "main: the design, its C model and report.json are in $out/"
