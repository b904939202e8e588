#!/usr/bin/env bash
# DSP-mapping check: every example and N seeded random laws (4 inputs, 2 outputs, up to 30
# terms, degree 4), each compiled at II = 1 and with --dsp 1, 2 and 4; every design must pass
# `shiftlaw verify` and yosys must find exactly the multipliers the compiler predicted.
# Too slow for the test suite (one Verilator build per design, about 5 s); runs two designs at a
# time:
#   scripts/random-laws-check.sh [N=50] [VECTORS=5000]
set -euo pipefail
cd "$(dirname "$0")/.."
n=${1:-50}
vectors=${2:-5000}
work=$(mktemp -d)
# Private copies: a rebuild during the run must not swap the binaries under it.
cp build/shiftlaw build/tests/random_law_tool "$work/"
shiftlaw="$work/shiftlaw"
gen="$work/random_law_tool"
seedRanges='--inputs x=[-3.1,0.5],y=[-2.7,2.9],z=[-3.8,3.8] --outputs u0=[-2,2]'

# One line per design: name|law file|compile flags.
jobs="$work/jobs"
: > "$jobs"
for ex in thesis_xyz thesis_raw pendulum two_output delfly_pd wide_ports; do
  echo "$ex|examples/$ex.law|" >> "$jobs"
done
echo "seed|examples/thesis.seed|--dialect seed $seedRanges" >> "$jobs"
echo "pysindy|examples/thesis.pysindy|--dialect pysindy --inputs x0=[-3.1,0.5],x1=[-2.7,2.9],x2=[-3.8,3.8] --outputs u0=[-2,2]" >> "$jobs"
for seed in $(seq 1 "$n"); do
  "$gen" "$seed" > "$work/law$seed.law"
  echo "random$seed|$work/law$seed.law|" >> "$jobs"
done

check() { # name law flags schedule
  local name=$1 law=$2 flags=$3 dsp=$4 out="$work/d-$1-$4"
  [ "$dsp" != pipelined ] && flags="$flags --dsp $dsp"
  # shellcheck disable=SC2086
  if ! "$shiftlaw" compile "$law" --out "$out" $flags > "$out.log" 2>&1; then
    echo "FAIL $name $dsp: compile: $(tail -1 "$out.log")"; return
  fi
  local top predicted found
  top=$(sed -n 's/.*"top": "\(.*\)".*/\1/p' "$out/report.json" | head -1)
  predicted=$(sed -n 's/.*"dsp_mults": \([0-9]*\).*/\1/p' "$out/report.json" | head -1)
  found=$(yosys -p "read_verilog $out/$top.v; hierarchy -top $top; proc; opt; wreduce; opt_clean; select -count t:\$mul" 2>&1 | sed -n 's/^\([0-9][0-9]*\) objects\.$/\1/p' | tail -1)
  if "$shiftlaw" verify "$out" --vectors "$vectors" > "$out.verify" 2>&1 && [ "$found" = "$predicted" ]; then
    echo "PASS $name $dsp: $predicted multipliers"
  else
    echo "FAIL $name $dsp: verify $(tail -1 "$out.verify"); predicted $predicted, yosys $found"
  fi
  rm -rf "$out"
}
export -f check
export work vectors shiftlaw
while IFS='|' read -r name law flags; do
  for dsp in pipelined 1 2 4; do printf '%s\0%s\0%s\0%s\0' "$name" "$law" "$flags" "$dsp"; done
done < "$jobs" | xargs -0 -n 4 -P 2 bash -c 'check "$@"' _ | tee "$work/results"
pass=$(grep -c '^PASS' "$work/results" || true)
fail=$(grep -c '^FAIL' "$work/results" || true)
echo "random-laws-check: $pass passed, $fail failed ($(wc -l < "$jobs") designs x 4 schedules)"
rm -rf "$work"
[ "$fail" -eq 0 ]
