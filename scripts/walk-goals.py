#!/usr/bin/env python3
"""Random walks to a goal pose (issue 34): straight ahead, side steps, turns in place.

    scripts/walk-goals.py N SEED OUT_DIR        (WBC=./target/release/wbc)

Draws N `kind = "walk"` tasks with a `[walk.goal]`: x in [0, 1.5] m, y in [-0.3, 0.3] m, yaw in
[-1.8, 1.8] rad, steps of 0.08-0.20 m, turns of 0.15-0.35 rad a footstep (0.8 s steps, 0.2 s
of double support). `wbc compile` judges each in MuJoCo; every accepted plan is played again
and its fall, largest landing error and final base pose printed. Ends with the totals; a turn
of more than 0.25 rad may be refused (the turned heel too close to the other sole).
"""

import json
import os
import random
import subprocess
import sys


def main():
    n, seed, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
    wbc = os.environ.get("WBC", "./target/release/wbc")
    model = os.path.abspath("models/hrp4.xml")
    rng = random.Random(seed)
    os.makedirs(out, exist_ok=True)
    accepted = fell = 0
    for i in range(n):
        x, y = round(rng.uniform(0.0, 1.5), 3), round(rng.uniform(-0.3, 0.3), 3)
        yaw, step = round(rng.uniform(-1.8, 1.8), 3), round(rng.uniform(0.08, 0.2), 3)
        turn = round(rng.uniform(0.15, 0.35), 3)
        task = os.path.join(out, f"goal_{i}.toml")
        with open(task, "w") as f:
            f.write(
                f'name = "goal_{i}"\nkind = "walk"\ndt_s = 0.005\nmodel = "{model}"\n'
                f"[walk]\nstep_length_m = {step}\nstep_s = 0.8\ndouble_support_s = 0.2\n"
                f"turn_step_rad = {turn}\n[walk.goal]\nx_m = {x}\ny_m = {y}\nyaw_rad = {yaw}\n"
            )
        plan = os.path.join(out, f"goal_{i}.mcap")
        c = subprocess.run([wbc, "compile", task, "-o", plan], capture_output=True, text=True)
        head = f"{i:2} x={x} m y={y} m yaw={yaw} rad step={step} m turn={turn} rad:"
        if c.returncode != 0:
            print(head, "refused:", (c.stderr.strip().splitlines() or ["?"])[-1][:160])
            continue
        accepted += 1
        p = subprocess.run([wbc, "play", plan, "--json"], capture_output=True, text=True)
        s = json.loads(p.stdout)
        fell += bool(s["fell"])
        bx, by = s["base_xy_final_m"]
        print(
            head,
            f"accepted; fell {s['fell']}, landings within {s['walk_landing_error_max_m'] * 1e3:.1f} mm,",
            f"base at ({bx:.3f}, {by:.3f}) m heading {s['base_yaw_final_rad']:.3f} rad",
        )
    print(f"walk goals, seed {seed}: accepted {accepted}/{n}; accepted that fell {fell}")


if __name__ == "__main__":
    main()
