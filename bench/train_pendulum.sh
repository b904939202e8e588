#!/usr/bin/env bash
# Pendulum-v1 teachers, the issue's benchmark: SAC and TD3 at 20k steps and PPO at 100k, three
# training seeds each, every policy evaluated on reset seeds 0..999 (deterministic). Prints a
# Markdown table; wall-clock is each run's own (two runs share the two cores). NET=zoo keeps the
# preset's own networks (SB3's: [256, 256] for SAC, [400, 300] for TD3).
#   bench/train_pendulum.sh [BUILD_DIR=build] [PRESET=zoo] [NET=64,64|zoo]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
preset=${2:-zoo}
net=${3:-64,64}
out=$(mktemp -d)
echo "| algo | preset | net | seed | steps | seconds | steps/s | mean (0..999) | std |"
echo "|---|---|---|---|---|---|---|---|---|"
for algo in sac td3 ppo; do
  netflag="--net $net"
  [ "$algo" = ppo ] && netflag=""   # PPO keeps SB3's [64, 64] tanh
  [ "$net" = zoo ] && netflag=""
  "$build/shiftlaw" train --env pendulum --algo "$algo" --preset "$preset" $netflag --seeds 0..2 \
    --no-plot --report-seeds 0..9 --out "$out/$algo" > /dev/null 2>&1
  for s in 0 1 2; do
    run="$out/$algo/runs/$algo-s$s"
    "$build/shiftlaw" eval --env pendulum --policy "$run" --seeds 0..999 --json "$run/eval.json" > /dev/null
    python3 - "$run" "$algo" "$preset" "$s" <<'PY'
import json, sys
run, algo, preset, seed = sys.argv[1:]
r = json.load(open(run + "/run.json")); e = json.load(open(run + "/eval.json"))
h = r["config"]["hyperparameters"]
net = ",".join(str(w) for w in h["net"]) + (f" ({h['activation']})" if algo == "ppo" else "")
print(f"| {algo} | {preset} | {net} | {seed} | {r['steps']} | {r['seconds']:.1f} | "
      f"{r['steps_per_second']:.0f} | {e['mean']:.1f} | {e['std']:.1f} |")
PY
  done
done
rm -rf "$out"
