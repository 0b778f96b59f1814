#!/usr/bin/env python3
"""Shoves at walk_1m's waist (issue 34's capture-point stepping): which stand, which fall.

    scripts/shove-grid.py OUT_DIR [VARIANT...]     (WBC=./target/release/wbc)

Compiles tasks/walk_1m.toml once, then plays it shoved for 0.1 s at 3.75, 4.0, 5.35 and 5.6 s
(single supports of both feet, early and late in the swing) by 120, 140 and 160 N forwards
and back and 80, 115 and 150 N to either side: 48 shoves. Each is played once per VARIANT, a
string of `wbc play` options (default: "--no-step-adjust", the footsteps as planned, and "",
wbc play's default, capture-point stepping). Prints
each shove's outcome and each variant's falls. SHOVE_TIMES, SHOVE_X and SHOVE_Y (comma
lists, in s and N) replace the times and the forces.
"""

import json
import os
import subprocess
import sys

def numbers(name, default):
    v = os.environ.get(name)
    return [float(x) for x in v.split(",")] if v else default


TIMES = numbers("SHOVE_TIMES", [3.75, 4.0, 5.35, 5.6])
SAGITTAL = numbers("SHOVE_X", [120, 140, 160])
LATERAL = numbers("SHOVE_Y", [80, 115, 150])
FORCES = [(f, 0) for f in SAGITTAL] + [(-f, 0) for f in SAGITTAL]
FORCES += [(0, f) for f in LATERAL] + [(0, -f) for f in LATERAL]


def play(wbc, plan, shove, extra):
    fx, fy = shove[0]
    args = [wbc, "play", plan, "--json", "--shove", f"{fx},{fy}@{shove[1]}", *extra]
    p = subprocess.run(args, capture_output=True, text=True)
    if p.returncode != 0:
        return None
    return json.loads(p.stdout)


def main():
    out = sys.argv[1]
    variants = sys.argv[2:] or ["--no-step-adjust", ""]
    wbc = os.environ.get("WBC", "./target/release/wbc")
    os.makedirs(out, exist_ok=True)
    plan = os.path.join(out, "walk_1m.mcap")
    subprocess.run([wbc, "compile", "tasks/walk_1m.toml", "-o", plan], check=True,
                   capture_output=True)
    fell = [0] * len(variants)
    for t in TIMES:
        for f in FORCES:
            row = []
            for i, v in enumerate(variants):
                s = play(wbc, plan, (f, t), v.split())
                down = s is None or s["fell"]
                fell[i] += down
                row.append(f"[{v or 'default'}] fell {down}")
            print(f"shove ({f[0]:4.0f}, {f[1]:4.0f}) N at {t:4} s: " + "; ".join(row), flush=True)
    n = len(TIMES) * len(FORCES)
    print(f"{n} shoves, falls: " + ", ".join(
        f"[{v or 'default'}] {k}" for v, k in zip(variants, fell)))


if __name__ == "__main__":
    main()
