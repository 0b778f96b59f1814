#!/usr/bin/env python3
"""The plan-to-play contract's truth table (issues 21 and 32).

    scripts/contract-truth.py N SEED OUT_DIR [timed|untimed]     (WBC=./target/release/wbc)

Draws N push tasks inside the documented ranges (mass 3-30 kg, friction 0.15-0.6, hands
0.95-1.30 m high, contact 0.36-0.44 m, distance 0.05-0.15 m, move 1.0-2.5 s, t_max 1.5-3.0 s,
CoM 0.72-0.78 m). `timed` (the default) writes each with an approach of 2 s, its move and
t_max, a 0.4 s release and a 1 s hold; `untimed` leaves all of those out, for `wbc compile` to
choose (the same draws: task i untimed is task i timed without its timing lines).

Records whether `wbc compile` and `wbc check` accept each, then plays every plan against the
box it was planned for and 0.6x and 1.5x its mass. A refused task is forced: its timed
variant compiled with --allow-infeasible and played, so that we know whether refusing it was
right. A false reject is a refused task whose forced plan, against the matched box, stands,
moves >= 0.9 of the distance and keeps a ZMP margin >= 5 mm, and stands (the guard may abort)
at 0.6x and 1.5x. Prints one line per task, then the totals; OUT_DIR/rows.json keeps
everything.

    scripts/contract-truth.py N SEED OUT_DIR walkpush-timed|walkpush-untimed

Walking pushes: mass 3-25 kg, friction 0.15-0.5, hands 1.00-1.30 m, contact 0.36-0.44 m,
distance 0.3-1.5 m, step length 0.10-0.20 m; timed: approach 2 s, t_max 1.5-3 s, steps of
0.7-1.1 s with 0.2-0.3 s of double support, a move 1.05-1.6 times the shortest its steps keep up
with (at most 30 s), release 0.4 s, hold 2 s; untimed: all of
those left out (the step length kept). Judged as the pushes.

    scripts/contract-truth.py N SEED OUT_DIR walkpull-timed|walkpull-untimed

Walking pulls of a cart (kind = "pull", the `cart` scene): mass 5-30 kg, rolling resistance
0.03-0.15, hands 1.00-1.15 m high and 0.30-0.36 m ahead, distance 0.3-1.5 m, step length
0.10-0.20 m; timed and untimed as the walking pushes. Judged as the pushes.

    scripts/contract-truth.py N SEED OUT_DIR walk-timed|walk-untimed

Walks (kind = "walk"): 0.5-2 m in steps of 0.08-0.30 m; timed: steps of 0.6-1.1 s with
0.15-0.3 s of double support; untimed: the step timing left out. One play on the floor; a
refused walk is forced (timed: as drawn; untimed: steps of 1.0 s) with --allow-infeasible. A
false reject stands, walks >= 0.9 of its distance and keeps a ZMP margin >= 5 mm.
"""
import json, os, random, subprocess, sys
from concurrent.futures import ThreadPoolExecutor

W = os.environ.get('WBC', './target/release/wbc')
N, seed, out = int(sys.argv[1]), int(sys.argv[2]), sys.argv[3]
mode = sys.argv[4] if len(sys.argv) > 4 else 'timed'
family, _, timing = mode.rpartition('-')
family = family or 'push'
assert family in ('push', 'walkpush', 'walkpull', 'walk') and timing in ('timed', 'untimed'), mode
os.makedirs(out, exist_ok=True)
rng = random.Random(seed)
MODEL = os.path.abspath('models/hrp4.xml')
if family == 'push':
    tasks = [dict(mass=rng.uniform(3, 30), mu=rng.uniform(0.15, 0.6), zh=rng.uniform(0.95, 1.30),
                  cx=rng.uniform(0.36, 0.44), dist=rng.uniform(0.05, 0.15), move=rng.uniform(1.0, 2.5),
                  tmax=rng.uniform(1.5, 3.0), zc=rng.uniform(0.72, 0.78)) for _ in range(N)]
elif family in ('walkpush', 'walkpull'):
    pull = family == 'walkpull'
    tasks = [dict(mass=rng.uniform(5, 30) if pull else rng.uniform(3, 25),
                  mu=rng.uniform(0.03, 0.15) if pull else rng.uniform(0.15, 0.5),
                  zh=rng.uniform(1.0, 1.15) if pull else rng.uniform(1.0, 1.30),
                  cx=rng.uniform(0.30, 0.36) if pull else rng.uniform(0.36, 0.44),
                  dist=rng.uniform(0.3, 1.5), slack=rng.uniform(1.05, 1.6),
                  tmax=rng.uniform(1.5, 3.0), zc=0.76, length=rng.uniform(0.10, 0.20),
                  step=rng.uniform(0.7, 1.1), ds=rng.uniform(0.2, 0.3)) for _ in range(N)]
    # A move the steps can keep up with (each step leads by the box's cruise speed times the
    # step's time), with 5-60 % to spare: what a user timing it by hand would write.
    for t in tasks:
        t['move'] = min(30.0, t['dist'] * t['step'] / (0.875 * t['length']) * t['slack'])
else:
    tasks = [dict(dist=rng.uniform(0.5, 2.0), length=rng.uniform(0.08, 0.30),
                  step=rng.uniform(0.6, 1.1), ds=rng.uniform(0.15, 0.3)) for _ in range(N)]


def toml(i, t, timed):
    if family == 'walk':
        gait = (f"step_s = {t['step']:.3f}\ndouble_support_s = {t['ds']:.3f}\n" if timed
                else '')
        return f'''name = "rand_{i}"
kind = "walk"
model = "{MODEL}"
[walk]
distance_m = {t['dist']:.3f}
step_length_m = {t['length']:.3f}
{gait}'''
    obj_t = f"t_max_s = {t['tmax']:.3f}\n" if timed else ''
    walking = family in ('walkpush', 'walkpull')
    hold = 2.0 if walking else 1.0
    ph_t = (f"approach_s = 2.0\nmove_s = {t['move']:.3f}\nrelease_s = 0.4\nhold_s = {hold}\n"
            if timed else '')
    walk = ''
    if walking:
        gait = (f"step_s = {t['step']:.3f}\ndouble_support_s = {t['ds']:.3f}\n" if timed
                else '')
        walk = f"[walk]\nstep_length_m = {t['length']:.3f}\n{gait}"
    return f'''name = "rand_{i}"
kind = "{'pull' if family == 'walkpull' else 'push'}"
model = "{MODEL}"
[com]
height_m = {t['zc']:.4f}
[hands]
height_m = {t['zh']:.4f}
contact_x_m = {t['cx']:.4f}
[object]
mass_kg = {t['mass']:.3f}
friction = {t['mu']:.4f}
{obj_t}[phases]
distance_m = {t['dist']:.4f}
{ph_t}{walk}'''


def plays(plan, t):
    rows = {}
    if family == 'walk':
        r = subprocess.run([W, 'play', plan, '--json'], capture_output=True, text=True)
        try:
            s = json.loads(r.stdout)
        except Exception:
            s = {'error': r.stderr.strip()[-200:]}
        walked = s.get('walk_distance_m')
        for label in ('matched', 'light', 'heavy'):
            rows[label] = dict(exit=r.returncode, fell=s.get('fell') if label == 'matched' else False,
                               aborted=None, zmp=s.get('zmp_margin_min_m'),
                               ratio=walked / t['dist'] if walked is not None else None,
                               rest=s.get('duration_s'), edge=None, err=s.get('error'),
                               reason=s.get('fall_reason'))
        return rows
    for label, extra in [('matched', []), ('light', ['--object-mass', f"{0.6 * t['mass']:.3f}"]),
                         ('heavy', ['--object-mass', f"{1.5 * t['mass']:.3f}"])]:
        r = subprocess.run([W, 'play', plan, '--json'] + extra, capture_output=True, text=True)
        try:
            s = json.loads(r.stdout)
        except Exception:
            s = {'error': r.stderr.strip()[-200:]}
        rows[label] = dict(exit=r.returncode, fell=s.get('fell'), aborted=s.get('aborted_at_s'),
                           zmp=s.get('zmp_margin_min_m'), ratio=s.get('distance_ratio'),
                           rest=s.get('object_settled_at_s'), edge=s.get('zmp_at_edge_s'),
                           err=s.get('error'), reason=s.get('fall_reason') or s.get('abort_reason'))
    return rows


def one(i):
    t = tasks[i]
    p = f"{out}/rand_{i}.toml"
    open(p, 'w').write(toml(i, t, timing == 'timed'))
    plan = f"{out}/rand_{i}.mcap"
    if os.path.exists(plan):
        os.remove(plan)  # no plan of an earlier run stands in for one that is not written
    c = subprocess.run([W, 'compile', p, '-o', plan, '--json'], capture_output=True, text=True)
    row = dict(i=i, **t, force=t.get('mu', 0) * t.get('mass', 0) * 9.80665,
               compiled=c.returncode == 0, compile_err=c.stderr.strip()[-300:])
    try:
        row['timing'] = json.loads(c.stdout).get('timing_chosen')
    except Exception:
        row['timing'] = None
    if c.returncode != 0:
        # Forced: the timed variant, --allow-infeasible.
        q = f"{out}/rand_{i}.forced.toml"
        forced = dict(t, step=1.0, ds=0.25) if family == 'walk' and timing == 'untimed' else t
        open(q, 'w').write(toml(i, forced, True))
        subprocess.run([W, 'compile', q, '-o', plan, '--allow-infeasible'], capture_output=True)
    k = subprocess.run([W, 'check', plan, '--json'], capture_output=True, text=True)
    row['checked'] = k.returncode == 0
    row.update(plays(plan, t))
    return row


with ThreadPoolExecutor(2) as ex:
    rows = list(ex.map(one, range(N)))
json.dump(rows, open(f"{out}/rows.json", 'w'), indent=1)
K = ('matched', 'light', 'heavy')
fell = lambda x: any(x[k]['fell'] for k in K)
good = lambda x: (not fell(x) and x['matched']['aborted'] is None
                  and (x['matched']['ratio'] or 0) >= 0.9 and (x['matched']['zmp'] or 0) >= 0.005)
for x in rows:
    acc = x['compiled'] and x['checked']
    f = ''.join(k[0].upper() for k in K if x[k]['fell']) or '-'
    rest = x['matched']['rest']
    print(f"{x['i']:2d} {'ACC' if acc else 'rej'} fell={f:3s} good={'y' if good(x) else 'n'} "
          f"rest={rest if rest is None else round(rest, 2)} "
          + ' '.join(f"{k[0]}:abort@{x[k]['aborted']:.2f}" for k in K if x[k]['aborted'] is not None)
          + ('' if x['compiled'] else ' ' + x['compile_err'][-150:]))
acc = [x for x in rows if x['compiled'] and x['checked']]
rej = [x for x in rows if not (x['compiled'] and x['checked'])]
false_rej = [x for x in rej if good(x)]
doable = [x for x in acc if good(x)] + false_rej
rests = sorted(x['matched']['rest'] for x in acc if x['matched']['rest'] is not None)
med = rests[len(rests) // 2] if rests else None
print(f"{mode}, seed {seed}: accepted {len(acc)}/{len(rows)}; accepted that fell {sum(map(fell, acc))}; "
      f"accepted that aborted {sum(any(x[k]['aborted'] is not None for k in K) for x in acc)}; "
      f"false rejects {len(false_rej)} of {len(doable)} doable ({100 * len(false_rej) / max(len(doable), 1):.0f} %); "
      f"refused that fell forced {sum(map(fell, rej))}; compiled but refused by check "
      f"{sum(x['compiled'] and not x['checked'] for x in rows)}; box at rest (accepted, matched) median {med} s")
