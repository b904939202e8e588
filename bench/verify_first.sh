#!/usr/bin/env bash
# What a design's verify costs the first and the second time: the thesis law (compile
# --max-error 0.02 --target ice40up5k) in a fresh directory, with a private shared cache that
# already holds Verilator's runtime (built once per installation, so not a design's cost) but
# no gappa answer. Prints a Markdown table of wall seconds (the median of RUNS runs).
#   bench/verify_first.sh [BUILD_DIR=build] [RUNS=3]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
runs=${2:-3}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
export SHIFTLAW_CACHE_DIR="$out/cache"
# Warm the runtime with another design.
"$build/shiftlaw" compile examples/two_output.law --out "$out/warm" > /dev/null 2>&1
"$build/shiftlaw" verify "$out/warm" --search 0 > /dev/null 2>&1
seconds() { # seconds of one command, wall
  local start end
  start=$(date +%s.%N)
  "$@" > /dev/null 2>&1
  end=$(date +%s.%N)
  echo "$end - $start" | bc
}
median() { sort -n | awk '{a[NR] = $1} END {printf "%.2f", a[int((NR + 1) / 2)]}'; }
declare -A t
for run in $(seq "$runs"); do
  dir="$out/thesis-$run"
  rm -rf "$SHIFTLAW_CACHE_DIR/gappa"
  "$build/shiftlaw" compile examples/thesis_xyz.law --out "$dir" --max-error 0.02 \
    --target ice40up5k > /dev/null 2>&1
  t[first]+="$(seconds "$build/shiftlaw" verify "$dir")"$'\n'
  t[second]+="$(seconds "$build/shiftlaw" verify "$dir")"$'\n'
  t[search0]+="$(seconds "$build/shiftlaw" verify "$dir" --search 0)"$'\n'
  t[netlist_first]+="$(seconds "$build/shiftlaw" verify "$dir" --netlist)"$'\n'
  t[netlist_second]+="$(seconds "$build/shiftlaw" verify "$dir" --netlist)"$'\n'
done
m() { printf '%s' "${t[$1]}" | median; }
echo "| verify (thesis law, ice40up5k) | first | second |"
echo "|---|---|---|"
echo "| RTL, C and interpreter, 100,008 vectors, the search, gappa | $(m first) s | $(m second) s |"
echo "| the same, --search 0 | | $(m search0) s |"
echo "| --netlist (after the RTL's first) | $(m netlist_first) s | $(m netlist_second) s |"
