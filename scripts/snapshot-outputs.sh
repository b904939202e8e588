#!/usr/bin/env bash
# Every example compiled under every configuration the docs use, into one folder, so that a
# refactoring can prove it changed no output:
#   scripts/snapshot-outputs.sh /tmp/before      # on the old commit
#   scripts/snapshot-outputs.sh /tmp/after       # on the new one
#   diff -r /tmp/before /tmp/after && echo identical
# Also records a deterministic student search (distill) and verify's vectors, whose results
# must not move either. About a minute on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: scripts/snapshot-outputs.sh OUTDIR}
bin=${SHIFTLAW:-build/shiftlaw}
rm -rf "$out"
mkdir -p "$out"

configs=(
  "default|"
  "up5k|--target ice40up5k"
  "up5k-e02|--target ice40up5k --max-error 0.02"
  "up5k-dsp2|--target ice40up5k --max-error 0.02 --dsp 2"
  "hx8k|--target ice40hx8k --max-error 0.01"
  "xc7|--target xc7 --max-error 0.02"
  "ecp5-dsp1|--target ecp5 --dsp 1 --max-error 0.02"
  "sbq|--coeffs sbq --max-error 0.01"
  "csd2|--coeffs csd:2 --sbq-range -6:3 --frac-bits 10"
  "inline|--inline-lets --dsp 3"
)
seed_ranges=(--inputs "x=[-3.1,0.5],y=[-2.7,2.9],z=[-3.8,3.8]" --outputs "u0=[-2,2]")
pysindy_ranges=(--inputs "x0=[-3.1,0.5],x1=[-2.7,2.9],x2=[-3.8,3.8]" --outputs "u0=[-2,2]")

for law in examples/*.law examples/thesis.seed examples/thesis.pysindy; do
  name=$(basename "$law")
  extra=()
  case "$law" in
    *.seed) extra=(--dialect seed "${seed_ranges[@]}") ;;
    *.pysindy) extra=(--dialect pysindy "${pysindy_ranges[@]}") ;;
  esac
  for entry in "${configs[@]}"; do
    tag=${entry%%|*}
    read -r -a flags <<< "${entry#*|}"
    dir="$out/$name/$tag"
    rc=0
    "$bin" compile "$law" "${extra[@]}" "${flags[@]}" --out "$dir" > /dev/null 2> "$out/$name.$tag.err" || rc=$?
    echo "exit $rc" >> "$out/$name.$tag.err"
  done
done

# verify: the same vectors and the same verdict.
"$bin" verify "$out/thesis_xyz.law/up5k-e02" --vectors 2000 > "$out/verify-thesis.txt" 2>&1
"$bin" verify "$out/thesis_xyz.law/up5k-dsp2" --vectors 500 > "$out/verify-dsp2.txt" 2>&1

rm -rf "$out"/*/*/.verify # verify's build cache: paths and object files

# The student search: a small seeded teacher, its rollout, and a seeded distillation.
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" train --env pendulum --algo ppo --preset fast --steps 30000 --seeds 0 --threads 1 --no-plot \
  --select-seeds 1000..1004 --report-seeds 0..9 --out "$work/teacher" > /dev/null 2>&1
cp "$work/teacher/best/policy.json" "$out/teacher-policy.json"
"$bin" rollout --policy "$work/teacher/best" --env pendulum --episodes 6 --first-seed 3 --out "$out/roll.csv" > /dev/null 2>&1
"$bin" distill --data "$out/roll.csv" --inputs cos_th,sin_th,thdot --targets torque --env pendulum \
  --quant sbq:-6:7 --grid students --max-terms 10 --eval-seeds 2000..2009 \
  --out "$out/student.law" --table "$out/candidates.md" > /dev/null 2>&1
# Paths and timings differ run to run: drop them from what is compared.
find "$out" -type f \( -name '*.err' -o -name '*.txt' -o -name student.law \) -exec sed -i -E "s#$out#OUT#g; s/[0-9.]+ (ms|s)\b/T \1/g" {} +
find "$out" -name report.json -exec sed -i -E 's/"(millis|ms|seconds|time_ms)": [0-9.e+-]+/"\1": 0/g' {} +
echo "snapshot in $out: $(find "$out" -type f | wc -l) files"
