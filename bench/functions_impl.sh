#!/usr/bin/env bash
# sin, cos and tanh as tables or as CORDICs: examples/functions.law compiled with --functions
# table and cordic at two error targets, verified, and synthesised (3 placement seeds on the
# iCE40 UP5K; yosys synth_xilinx on xc7). Prints a Markdown table of what each costs.
#   bench/functions_impl.sh [BUILD_DIR=build] [LAW=examples/functions.law]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
law=${2:-examples/functions.law}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
echo "| target | --functions | --max-error | sin/cos | error_bound | worst found | latency | DSPs | EBR/BRAM | LUTs | FFs | LCs | Fmax MHz |"
echo "|---|---|---|---|---|---|---|---|---|---|---|---|---|"
for target in ice40up5k xc7; do
  for err in default 0.001; do
    for fn in table cordic; do
      dir="$out/$target-$fn-$err"
      flags="--target $target --functions $fn"
      [ "$err" = default ] || flags="$flags --max-error $err"
      "$build/shiftlaw" compile "$law" --out "$dir" $flags > /dev/null 2>&1
      "$build/shiftlaw" verify "$dir" > "$dir/verify.txt" 2>&1
      "$build/shiftlaw" synth "$dir" > /dev/null 2>&1
      python3 - "$dir" "$target" "$fn" "$err" <<'PY'
import json, sys
d, target, fn, err = sys.argv[1:]
r = json.load(open(d + "/report.json")); s = json.load(open(d + "/synth.json"))
import re
worst = float(re.search(r"max \|error\| (\S+)", open(d + "/verify.txt").read()).group(1))
trig = sorted({f["implementation"] + (" " + f.get("symmetry", "") if f["implementation"] == "table" else "")
               for f in r["functions"] if not f["name"].startswith("tanh")})
lcs = s.get("utilization", {}).get("ICESTORM_LC", {}).get("used", "-")
fmax = f'{s["fmax_mhz"]:.1f}' if "fmax_mhz" in s else "-"
print(f'| {target} | {fn} | {err} | {", ".join(trig)} | {r["error_bound"]:.3g} | '
      f'{worst:.3g} | {r["latency_cycles"]} | {s["dsps"]} | {s["brams"]} | '
      f'{s["luts"]} | {s["ffs"]} | {lcs} | {fmax} |')
PY
    done
  done
done
