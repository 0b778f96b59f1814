#!/usr/bin/env python3
"""Seeded random push tasks through the plan-to-play contract (issue 21).

    scripts/random-tasks.py ./target/release/wbc N SEED OUT_DIR

Draws N push tasks inside the documented ranges (mass 3-30 kg, friction 0.15-0.6, hands
0.95-1.30 m high, contact 0.36-0.44 m, distance 0.05-0.15 m, move 1.0-2.5 s, t_max 1.5-3.0 s,
CoM 0.72-0.78 m), compiles and checks each (a refused one again with --allow-infeasible),
plays every plan against the box it was planned for and against 0.6x and 1.5x its mass, and
prints how many were accepted, how many accepted plans fell, and how many refused ones would
have played fine. OUT_DIR/rows.json keeps every outcome.
"""
import json, random, subprocess, sys, os
W = sys.argv[1]; N = int(sys.argv[2]); seed = int(sys.argv[3]); out = sys.argv[4]
os.makedirs(out, exist_ok=True)
rng = random.Random(seed)
rows = []
for i in range(N):
    t = dict(mass=rng.uniform(3,30), mu=rng.uniform(0.15,0.6), zh=rng.uniform(0.95,1.30), cx=rng.uniform(0.36,0.44),
             dist=rng.uniform(0.05,0.15), move=rng.uniform(1.0,2.5), tmax=rng.uniform(1.5,3.0), zc=rng.uniform(0.72,0.78))
    toml = f'''name = "rand_{i}"
kind = "push"
[com]
height_m = {t['zc']:.4f}
[hands]
height_m = {t['zh']:.4f}
contact_x_m = {t['cx']:.4f}
[object]
mass_kg = {t['mass']:.3f}
friction = {t['mu']:.4f}
t_max_s = {t['tmax']:.3f}
[phases]
approach_s = 2.0
move_s = {t['move']:.3f}
distance_m = {t['dist']:.4f}
release_s = 0.4
hold_s = 1.0
'''
    p = f"{out}/rand_{i}.toml"; open(p,'w').write(toml)
    plan = f"{out}/rand_{i}.mcap"
    c = subprocess.run([W,'compile',p,'-o',plan,'--json'],capture_output=True,text=True)
    row = dict(i=i, **t, force=t['mu']*t['mass']*9.80665, compiled=c.returncode==0)
    if c.returncode != 0:
        row['compile_err'] = c.stderr.strip()[-200:]
        subprocess.run([W,'compile',p,'-o',plan,'--allow-infeasible'],capture_output=True)
    k = subprocess.run([W,'check',plan,'--json'],capture_output=True,text=True)
    row['checked'] = k.returncode==0
    for label, extra in [('matched',[]),('light',['--object-mass',f"{0.6*t['mass']:.3f}"]),('heavy',['--object-mass',f"{1.5*t['mass']:.3f}"])]:
        r = subprocess.run([W,'play',plan,'--json']+extra,capture_output=True,text=True)
        try: s = json.loads(r.stdout)
        except Exception: s = {'error': r.stderr.strip()[-200:]}
        row[label] = dict(exit=r.returncode, fell=s.get('fell'), aborted=s.get('aborted_at_s'), zmp=s.get('zmp_margin_min_m'), moved=s.get('object_displacement_m'), unreach=s.get('unreachable_cycles'), err=s.get('error'), reason=s.get('fall_reason') or s.get('abort_reason'))
    rows.append(row)
    acc = row['compiled'] and row['checked']
    print(i, 'ACC' if acc else 'rej', f"F={row['force']:.0f}N zh={t['zh']:.2f}", {k:(row[k]['fell'], row[k]['exit']) for k in ('matched','light','heavy')}, flush=True)
json.dump(rows, open(f"{out}/rows.json",'w'), indent=1)
acc = [r for r in rows if r['compiled'] and r['checked']]
rej = [r for r in rows if not (r['compiled'] and r['checked'])]
def fell(r, k): return r[k]['fell'] is True
print(f"accepted {len(acc)}/{len(rows)}; falls among accepted: matched {sum(fell(r,'matched') for r in acc)}, light {sum(fell(r,'light') for r in acc)}, heavy {sum(fell(r,'heavy') for r in acc)}; any {sum(any(fell(r,k) for k in ('matched','light','heavy')) for r in acc)}")
print(f"rejected that would play fine (matched and 0.6-1.5x, no fall): {sum(not any(fell(r,k) for k in ('matched','light','heavy')) for r in rej)}/{len(rej)}")
