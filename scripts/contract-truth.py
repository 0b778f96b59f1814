#!/usr/bin/env python3
"""The plan-to-play contract's truth table (issue 21).

    scripts/contract-truth.py N SEED OUT_DIR     (WBC=./target/release/wbc by default)

Draws N push tasks inside the documented ranges (mass 3-30 kg, friction 0.15-0.6, hands
0.95-1.30 m high, contact 0.36-0.44 m, distance 0.05-0.15 m, move 1.0-2.5 s, t_max 1.5-3.0 s,
CoM 0.72-0.78 m),
records whether `wbc compile` and `wbc check` accept each, then plays every plan (a refused
one compiled with --allow-infeasible) against the box it was planned for and 0.6x and 1.5x
its mass. Prints per task whether it fell (upper case) or stood on a toe for more than
0.25 s (lower case), and the totals; OUT_DIR/rows.json keeps everything.
"""
import json,subprocess,sys,random,os
from concurrent.futures import ThreadPoolExecutor
W=os.environ.get('WBC','./target/release/wbc'); N=int(sys.argv[1]); seed=int(sys.argv[2]); out=sys.argv[3]
os.makedirs(out,exist_ok=True)
rng=random.Random(seed)
tasks=[]
for i in range(N):
    t=dict(mass=rng.uniform(3,30), mu=rng.uniform(0.15,0.6), zh=rng.uniform(0.95,1.30), cx=rng.uniform(0.36,0.44),
           dist=rng.uniform(0.05,0.15), move=rng.uniform(1.0,2.5), tmax=rng.uniform(1.5,3.0), zc=rng.uniform(0.72,0.78))
    tasks.append(t)
def one(i):
    t=tasks[i]
    toml=f'''name = "rand_{i}"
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
    p=f"{out}/rand_{i}.toml"; open(p,'w').write(toml); plan=f"{out}/rand_{i}.mcap"
    c=subprocess.run([W,'compile',p,'-o',plan,'--json'],capture_output=True,text=True)
    row=dict(i=i,**t,force=t['mu']*t['mass']*9.80665,compiled=c.returncode==0,compile_err=c.stderr.strip()[-300:])
    if c.returncode!=0: subprocess.run([W,'compile',p,'-o',plan,'--allow-infeasible'],capture_output=True)
    k=subprocess.run([W,'check',plan,'--json'],capture_output=True,text=True)
    row['checked']=k.returncode==0
    try: row['check']=json.loads(k.stdout)
    except Exception: row['check']=None
    for label,extra in [('matched',[]),('light',['--object-mass',f"{0.6*t['mass']:.3f}"]),('heavy',['--object-mass',f"{1.5*t['mass']:.3f}"])]:
        r=subprocess.run([W,'play',plan,'--json']+extra,capture_output=True,text=True)
        try: s=json.loads(r.stdout)
        except Exception: s={'error':r.stderr.strip()[-200:]}
        row[label]=dict(exit=r.returncode,fell=s.get('fell'),aborted=s.get('aborted_at_s'),zmp=s.get('zmp_margin_min_m'),moved=s.get('object_displacement_m'),unreach=s.get('unreachable_cycles'),edge=s.get('zmp_at_edge_s'),fpeak=s.get('hand_force_peak_n'),err=s.get('error'),reason=s.get('fall_reason') or s.get('abort_reason'))
    return row
with ThreadPoolExecutor(2) as ex: rows=list(ex.map(one,range(N)))
json.dump(rows,open(f"{out}/rows.json",'w'),indent=1)
for x in rows:
    f=''.join(k[0].upper() if x[k]['fell'] else k[0] for k in ('matched','light','heavy') if x[k]['fell'] or (x[k]['edge'] or 0)>0.02)
    print(f"{x['i']:2d} {'ACC' if x['compiled'] and x['checked'] else 'rej'} fell={f or '-':3s} "+' '.join(f"{k[0]}:abort@{x[k]['aborted']:.2f}" for k in ('matched','light','heavy') if x[k]['aborted'] is not None)+' '+' '.join(f"{k[0]}:{'F' if x[k]['fell'] else ''}e{x[k]['edge']:.2f}" for k in ('matched','light','heavy'))+' '+(x['compile_err'][-160:] if not x['compiled'] else ''))
acc=[x for x in rows if x['compiled'] and x['checked']]; rej=[x for x in rows if not (x['compiled'] and x['checked'])]
F=lambda x: any(x[k]['fell'] for k in ('matched','light','heavy'))
E=lambda x: any((x[k]['edge'] or 0)>0.25 for k in ('matched','light','heavy'))
A=lambda x: any(x[k]['aborted'] is not None for k in ('matched','light','heavy'))
print(f"accepted {len(acc)}/{len(rows)}; accepted that fell {sum(map(F,acc))}; accepted that aborted {sum(map(A,acc))}; refused that aborted {sum(map(A,rej))} (of which fell {sum(A(x) and F(x) for x in rej)}); accepted on a toe >0.25 s {sum(E(x) and not F(x) for x in acc)}; refused that play fine (no fall, no toe) {sum(not F(x) and not E(x) for x in rej)}/{len(rej)}; refused that do not fall {sum(not F(x) for x in rej)}/{len(rej)}")
