#!/usr/bin/env bash
# Random-law check for the DSP mapping: N seeded random laws (4 inputs, 2 outputs, up to 30
# terms, degree 4), each compiled at II = 1 and with --dsp 1, 2 and 4; every design must pass
# `shiftlaw verify` and yosys must find exactly the multipliers the compiler predicted.
# Too slow for the test suite (one Verilator build per design); run it by hand:
#   scripts/random-laws-check.sh [N=50] [VECTORS=5000]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-50}
vectors=${2:-5000}
work=$(mktemp -d)
gen=build/tests/random_law_tool
pass=0 fail=0
for seed in $(seq 1 "$n"); do
  "$gen" "$seed" > "$work/law$seed.law"
  for dsp in pipelined 1 2 4; do
    flags=""
    [ "$dsp" != pipelined ] && flags="--dsp $dsp"
    out="$work/d$seed-$dsp"
    if ! build/shiftlaw compile "$work/law$seed.law" --out "$out" $flags > "$out.log" 2>&1; then
      echo "seed $seed $dsp: compile failed: $(tail -1 "$out.log")"; fail=$((fail + 1)); continue
    fi
    top=$(sed -n 's/.*"top": "\(.*\)".*/\1/p' "$out/report.json" | head -1)
    predicted=$(sed -n 's/.*"dsp_mults": \([0-9]*\).*/\1/p' "$out/report.json" | head -1)
    found=$(yosys -p "read_verilog $out/$top.v; hierarchy -top $top; proc; opt; wreduce; opt_clean; select -count t:\$mul" 2>&1 | sed -n 's/^\([0-9][0-9]*\) objects\.$/\1/p' | tail -1)
    if build/shiftlaw verify "$out" --vectors "$vectors" > "$out.verify" 2>&1 && [ "$found" = "$predicted" ]; then
      pass=$((pass + 1))
    else
      echo "seed $seed $dsp: verify $(tail -1 "$out.verify"); predicted $predicted, yosys $found"; fail=$((fail + 1))
    fi
  done
done
echo "random-laws-check: $pass passed, $fail failed ($n laws x 4 schedules)"
rm -rf "$work"
[ "$fail" -eq 0 ]
