#!/usr/bin/env python3
"""How well `wbc probe` learns seeded random boxes (issue 15).

    scripts/probe-accuracy.py N SEED OUT_DIR     (WBC=./target/release/wbc by default)

Draws N boxes (mass 5-25 kg, friction 0.2-0.5, mu M g <= 52 N: what the 20 kg template's
safe force allows), probes each with `wbc probe --template tasks/push_box_20kg.toml`, compiles
the learned fast motion and plays it against the same box. Prints per box the estimates'
relative errors (M, mu, F_max), the force at which the box broke away, and the fast motion's
distance ratio; then the largest errors. OUT_DIR/rows.json keeps everything.
"""
import json, os, random, subprocess, sys

W = os.environ.get('WBC', './target/release/wbc')
n, seed, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
os.makedirs(out, exist_ok=True)
rng = random.Random(seed)
boxes = []
while len(boxes) < n:
    m, mu = round(rng.uniform(5, 25), 1), round(rng.uniform(0.2, 0.5), 2)
    if mu * m * 9.80665 <= 52.0:
        boxes.append((m, mu))
rows = []
for i, (m, mu) in enumerate(boxes):
    learned = os.path.join(out, f'learned_{i}.toml')
    p = subprocess.run([W, 'probe', '--template', 'tasks/push_box_20kg.toml', '--object-mass', str(m),
                        '--friction', str(mu), '-o', learned, '--json'], capture_output=True, text=True)
    r = json.loads(p.stdout)
    f_max = mu * m * 9.80665
    row = dict(m=m, mu=mu, outcome=r.get('outcome'), fell=r.get('fell'))
    if r.get('outcome') == 'learned':
        row.update(err_m=r['mass_kg'] / m - 1, err_mu=r['friction'] / mu - 1, err_f=r['force_n'] / f_max - 1,
                   err_breakaway=r['breakaway_force_n'] / f_max - 1)
        plan = os.path.join(out, f'learned_{i}.mcap')
        subprocess.run([W, 'compile', learned, '-o', plan], capture_output=True, check=True)
        s = json.loads(subprocess.run([W, 'play', plan, '--object-mass', str(m), '--friction', str(mu), '--json'],
                                      capture_output=True, text=True).stdout)
        row.update(fast_fell=s['fell'], fast_distance=s.get('distance_ratio'), fast_force_ratio=s.get('force_ratio'))
    rows.append(row)
    print(i, {k: (round(v, 3) if isinstance(v, float) else v) for k, v in row.items()}, flush=True)
json.dump(rows, open(os.path.join(out, 'rows.json'), 'w'), indent=1)
ok = [r for r in rows if r['outcome'] == 'learned']
worst = lambda k: max(abs(r[k]) for r in ok) if ok else float('nan')
print(f"learned {len(ok)}/{len(rows)}; worst |error|: M {worst('err_m'):.1%}, mu {worst('err_mu'):.1%}, "
      f"F_max {worst('err_f'):.1%}, breakaway {worst('err_breakaway'):.1%}; fast motions fell "
      f"{sum(1 for r in ok if r['fast_fell'])}; distance {min(r['fast_distance'] for r in ok):.2f}-"
      f"{max(r['fast_distance'] for r in ok):.2f} of the learned task's")
