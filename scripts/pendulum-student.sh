#!/usr/bin/env bash
# The whole student pipeline on Pendulum-v1 and its closed-loop table (the thesis's Table 6,
# over 1000 seeds instead of 10): SAC teacher -> rollout -> SINDy search with saturation-aware
# fits and closed-loop refinement -> SBQ law -> UP5K design -> fixed-point eval, RTL cosim
# and synthesis. Selection never sees the report seeds: refinement trains on 1000..1099,
# candidates are ranked on 2000..2199, everything is reported on 0..999.
#   scripts/pendulum-student.sh [OUT]      (about 3 minutes on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/pendulum-student}
bin=build/shiftlaw
quant=${QUANT:-sbq:-6:7}
mkdir -p "$out"
mean() { python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print(f\"{j['mean']:.2f} | {j['std']:.2f}\")" "$1"; }

"$bin" train --env pendulum --algo sac --preset zoo --net 64,64 --seeds 0 --out "$out/teacher"
"$bin" rollout --policy "$out/teacher/best" --env pendulum --episodes 100 --out "$out/roll.csv"
"$bin" distill --data "$out/roll.csv" --inputs cos_th,sin_th,thdot --targets torque \
  --env pendulum --quant "$quant" --saturation-aware --grid students --max-terms 16 \
  --eval-seeds 2000..2199 --refine-seeds 1000..1099 --refine-top 4 \
  --out "$out/student.law" --table "$out/candidates.md" 2> "$out/distill.log"
tail -1 "$out/distill.log"

# The winner's settings, from its header comment, give its float versions.
header=$(head -1 "$out/student.law")
library=$(sed 's/.*library \([^,]*\),.*/\1/' <<< "$header")
threshold=$(sed 's/.*threshold \([0-9.e+-]*\),.*/\1/' <<< "$header")
common=(--data "$out/roll.csv" --inputs cos_th,sin_th,thdot --targets torque --env pendulum
  --library "$library" --normalize-columns --threshold "$threshold" --saturation-aware)
"$bin" distill "${common[@]}" --out "$out/sindy_float.law" 2> /dev/null
"$bin" distill "${common[@]}" --refine-seeds 1000..1099 --out "$out/refined_float.law" 2> /dev/null

"$bin" eval --env pendulum --policy "$out/teacher/best" --seeds 0..999 --json "$out/teacher.json"
for law in sindy_float refined_float; do
  "$bin" eval --env pendulum --law "$out/$law.law" --mode float --seeds 0..999 --json "$out/$law.json"
done
"$bin" compile "$out/student.law" --out "$out/rtl" --target ice40up5k
"$bin" verify "$out/rtl"
"$bin" eval --env pendulum --law "$out/student.law" --mode fixed --seeds 0..999 --json "$out/fixed.json"
"$bin" cosim "$out/rtl" --env pendulum --seeds 0..999 --json "$out/cosim.json" --plot "$out/cosim.png"
"$bin" synth "$out/rtl" --seeds 3

terms() { grep -o '; [0-9]* terms' "$1" | grep -o '[0-9]*'; }
read -r dsps fmax luts <<< "$(python3 -c "
import json; j=json.load(open('$out/rtl/synth.json'))
print(j['dsps'], round(j['fmax_mhz'], 1), j['utilization']['ICESTORM_LC']['used'])")"
teacher=$(python3 -c "import json; print(json.load(open('$out/teacher.json'))['mean'])")
rtl=$(python3 -c "import json; print(json.load(open('$out/cosim.json'))['mean'])")
{
  echo "| controller | terms | mean return (seeds 0..999) | std |"
  echo "|---|---|---|---|"
  echo "| SAC teacher (64x64 MLP) | - | $(mean "$out/teacher.json") |"
  echo "| SINDy student, float ($library, saturation-aware) | $(terms "$out/sindy_float.law") | $(mean "$out/sindy_float.json") |"
  echo "| refined student, float | $(terms "$out/refined_float.law") | $(mean "$out/refined_float.json") |"
  echo "| SBQ student ($quant), fixed point | $(terms "$out/student.law") | $(mean "$out/fixed.json") |"
  echo "| SBQ student, RTL co-simulation (UP5K design) | $(terms "$out/student.law") | $(mean "$out/cosim.json") |"
  echo
  echo "RTL student - teacher: $(python3 -c "print(round($rtl - $teacher, 2))"); UP5K: $dsps SB_MAC16, $luts logic cells, median Fmax $fmax MHz."
} > "$out/table6.md"
cat "$out/table6.md"
