#!/usr/bin/env python3
"""Compares two scripts/snapshot-outputs.sh folders: every file byte for byte, except that a
report.json may differ in its "passes" list only by passes added there (schedule-dsp and
split-wide-products became listed passes in issue 11), and a .ir file may differ only in the
multiply bindings and stage flags those passes print. Prints each other difference; exit 1
if there is one.
    scripts/compare-snapshots.py /tmp/before /tmp/after
"""
import json, os, re, sys

before, after = sys.argv[1], sys.argv[2]
problems = []
def files(root):
    return {os.path.relpath(os.path.join(d, f), root) for d, _, fs in os.walk(root) for f in fs}
fa, fb = files(before), files(after)
for only in sorted(fa ^ fb):
    problems.append(f"only in one snapshot: {only}")
for rel in sorted(fa & fb):
    a = open(os.path.join(before, rel), "rb").read()
    b = open(os.path.join(after, rel), "rb").read()
    if a == b:
        continue
    if rel.endswith("report.json"):
        ja, jb = json.loads(a), json.loads(b)
        pa, pb = [p["name"] for p in ja.pop("passes")], [p["name"] for p in jb.pop("passes")]
        if ja == jb and [p for p in pb if p in pa] == pa and \
                set(pb) - set(pa) <= {"schedule-dsp", "split-wide-products"}:
            continue
    if rel.endswith(".ir"):
        strip = lambda t: re.sub(rb" \{(step \d+, dsp \d+|split \d+x\d+)(, split \d+x\d+)?\}| dsp-shared| products-split", b"", t)
        if strip(a) == strip(b):
            continue
    problems.append(f"differs: {rel}")
for p in problems:
    print(p)
print(f"{len(fa & fb)} files compared, {len(problems)} unexpected difference(s)")
sys.exit(1 if problems else 0)
