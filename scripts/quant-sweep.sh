#!/usr/bin/env bash
# Where quantisation breaks a student (issue 6, item 6): closed-loop return in bit-exact fixed
# point, on reset seeds 0..999, against
#   1. the SBQ exponent range, PTQ and QAT side by side (the QAT-vs-PTQ table), and
#   2. the port precision (fraction bits of the input and output ports, --frac-bits).
# Writes Markdown tables and a gnuplot PNG to OUT.
#   scripts/quant-sweep.sh DATA.csv OUT [DISTILL FLAGS...]
# The default student: --library poly:4 --normalize-columns --threshold 6.73 on a pendulum
# rollout (cos_th, sin_th, thdot -> torque), the best SBQ candidate of `distill --grid students`.
# RANGES="-6:7 -4:7 ..." picks the SBQ exponent ranges, BITS_QUANT the port sweep's quantiser.
# A refined student (docs/distill.md):
#   RANGES="-6:7 -6:5 -6:3 -3:7 -1:7" BITS_QUANT=sbq:-6:7 scripts/quant-sweep.sh DATA OUT \
#     --library poly:3 --normalize-columns --threshold 11.6 --saturation-aware --refine-seeds 1000..1099
set -euo pipefail
cd "$(dirname "$0")/.."
data=$1
out=$2
shift 2
flags=${*:-"--library poly:4 --normalize-columns --threshold 6.73"}
bin=build/shiftlaw
bits_quant=${BITS_QUANT:-sbq} # the quantiser of the port-precision sweep
bit_list="2 3 4 5 6 8 10 12"  # the port precisions swept
mkdir -p "$out"
common="--data $data --inputs cos_th,sin_th,thdot --targets torque --env pendulum $flags"
fixed_mean() { # law [compile flags] -> mean return over 0..999 in fixed point
  local law=$1; shift
  local dir="$out/design"
  rm -rf "$dir"
  "$bin" compile "$law" --out "$dir" "$@" > /dev/null 2>&1 || { echo "n/a"; return; }
  "$bin" eval --env pendulum --rtl "$dir" --mode fixed --seeds 0..999 --json "$out/e.json" > /dev/null
  python3 -c "import json; print(round(json.load(open('$out/e.json'))['mean'], 1))"
}

# shellcheck disable=SC2086
"$bin" distill $common --out "$out/float.law" > /dev/null 2>&1
float=$("$bin" eval --env pendulum --law "$out/float.law" --mode float --seeds 0..999 | sed 's/.*mean \([-0-9.]*\),.*/\1/')

{
  echo "| SBQ exponents | values | PTQ terms | PTQ return | QAT terms | QAT return |"
  echo "|---|---|---|---|---|---|"
  for range in ${RANGES:-"-8:3" "-6:3" "-4:3" "-3:2" "-2:2"}; do
    row="| [${range/:/, }] |"
    values=$(python3 -c "
lo,hi=map(int,'$range'.split(':'))
v={0.0}
for a in range(lo,hi+1):
  v|={2.0**a,-2.0**a}
  for b in range(lo,hi+1):
    if a!=b:
      for s in (1,-1):
        v|={2.0**a+s*2.0**b,-(2.0**a+s*2.0**b)}
print(len(v))")
    row="$row $values |"
    for qat in "" "--qat"; do
      # shellcheck disable=SC2086
      "$bin" distill $common --quant "sbq:$range" $qat --out "$out/q.law" > /dev/null 2>&1
      terms=$(grep -o '; [0-9]* terms' "$out/q.law" | grep -o '[0-9]*')
      row="$row $terms | $(fixed_mean "$out/q.law") |"
    done
    echo "$row"
  done
} > "$out/sbq.md"

{
  echo "| port fraction bits | return ($bits_quant, QAT) |"
  echo "|---|---|"
  # shellcheck disable=SC2086
  "$bin" distill $common --quant "$bits_quant" --qat --out "$out/q.law" > /dev/null 2>&1
  : > "$out/bits.dat"
  for bits in $bit_list; do
    ret=$(fixed_mean "$out/q.law" --frac-bits "$bits")
    echo "| $bits | $ret |"
    [ "$ret" != n/a ] && echo "$bits $ret" >> "$out/bits.dat"
  done
} > "$out/bits.md"

# The figure follows sim/plot.h's rules: names literal (noenhanced), the key outside the data,
# labelled axes (tests/test_plots.cpp draws this very script).
cat > "$out/sweep.gp" <<GP
set terminal pngcairo size 1100,600 font 'sans,12'
set termoption noenhanced
set output '$out/bits.png'
set title 'Student return vs port precision (bit-exact fixed point, reset seeds 0..999)'
set xlabel 'fraction bits of the input and output ports [bits]'
set ylabel 'mean return over 1000 episodes'
set key outside below center horizontal Left reverse height 1
set grid
set xrange [${bit_list%% *}-0.5:${bit_list##* }+0.5]
set xtics (${bit_list// /, })
set offsets 0, 0, graph 0.05, graph 0.05
plot '$out/bits.dat' using 1:2 with linespoints lw 2 pt 7 lc rgb '#0072B2' title '$bits_quant, QAT', \\
     $float with lines dt 2 lw 2 lc rgb '#D55E00' title 'float student ($float)'
GP
gnuplot "$out/sweep.gp"
echo "float student: $float"
cat "$out/sbq.md" "$out/bits.md"
