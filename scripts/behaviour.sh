#!/usr/bin/env bash
# Records what a wbc build does, to prove a refactor changes nothing (or to show what it
# changes): every bundled task compiled (LQ and QP) and checked, the thesis's experiments
# played with --log, two probes. Then compares two such records with `wbc diff`.
#
#   scripts/behaviour.sh record ./target/release/wbc /tmp/before
#   … change the code, make build …
#   scripts/behaviour.sh record ./target/release/wbc /tmp/after
#   scripts/behaviour.sh compare ./target/release/wbc /tmp/before /tmp/after [TOL]
#
# compare: plans byte-identical or within TOL (default 1e-9) channel by channel; logs within
# TOL (/play/timing, the wall clock, ignored); check verdicts, exit codes and probe reports
# (but for the realtime factor) identical. Exit 1 when anything differs.
set -uo pipefail

record() { # WBC OUT
  local W=$1 OUT=$2
  mkdir -p "$OUT/plans" "$OUT/exp"
  for t in tasks/*.toml; do
    local n; n=$(basename "$t" .toml)
    "$W" compile "$t" -o "$OUT/plans/$n.mcap" > /dev/null 2>&1 ||
      "$W" compile "$t" -o "$OUT/plans/$n.mcap" --allow-infeasible > /dev/null 2>&1
    "$W" compile "$t" -o "$OUT/plans/$n.qp.mcap" --solver qp --allow-infeasible > /dev/null 2>&1
    "$W" check "$OUT/plans/$n.mcap" --json 2>&1 | sed "s#$OUT#OUT#g" > "$OUT/plans/$n.check.json"
  done
  play() { # NAME TASK ARGS…
    local name=$1 task=$2; shift 2
    "$W" play "$OUT/plans/$task.mcap" --log "$OUT/exp/$name.log.mcap" --json "$@" \
      > "$OUT/exp/$name.json" 2> /dev/null
    echo "$name exit $?" >> "$OUT/exp/exits.txt"
  }
  play push_box_10kg push_box_10kg
  play pull_fridge_door pull_fridge_door
  for m in 10 20 30 inf; do play "push_box_20kg_vs_$m" push_box_20kg --object-mass "$m"; done
  play push_box_10kg_vs_30_no_limit push_box_10kg --object-mass 30 --no-speed-limit
  play push_box_10kg_vs_30_limit push_box_10kg --object-mass 30
  play push_force_sensor_10kg push_force_sensor_10kg --scene force_sensor
  for k in 30 40 50; do play "push_heavy_${k}kg" "push_heavy_${k}kg" --no-speed-limit; done
  "$W" probe --object-mass 12 --friction 0.35 -o "$OUT/exp/learned.toml" --json \
    > "$OUT/exp/probe.json" 2>&1
  echo "probe exit $?" >> "$OUT/exp/exits.txt"
  "$W" probe --object-mass inf --template tasks/push_box_20kg.toml -o "$OUT/exp/learned_inf.toml" \
    --json > "$OUT/exp/probe_inf.json" 2>&1
  echo "probe_inf exit $?" >> "$OUT/exp/exits.txt"
}

compare() { # WBC A B [TOL]
  local W=$1 A=$2 B=$3 tol=${4:-1e-9} bad=0
  for f in "$A"/plans/*.mcap; do
    local n; n=$(basename "$f")
    cmp -s "$f" "$B/plans/$n" && continue
    "$W" diff "$f" "$B/plans/$n" --tol "$tol" > /dev/null 2>&1 || { echo "plan differs: $n"; bad=1; }
  done
  for f in "$A"/exp/*.log.mcap; do
    local n; n=$(basename "$f")
    "$W" diff "$f" "$B/exp/$n" --tol "$tol" --ignore /play/timing || { echo "log differs: $n"; bad=1; }
  done | grep -v "0.000e0\|^channel\|^within"
  for f in "$A"/plans/*.check.json; do
    cmp -s "$f" "$B/plans/$(basename "$f")" || { echo "check differs: $(basename "$f")"; bad=1; }
  done
  diff "$A/exp/exits.txt" "$B/exp/exits.txt" > /dev/null || { echo "exit codes differ"; bad=1; }
  for p in probe probe_inf; do
    python3 - "$A/exp/$p.json" "$B/exp/$p.json" <<'PY' || bad=1
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:])
d = {k: (a[k], b.get(k)) for k in a if k != "realtime_factor" and a[k] != b.get(k)}
if d:
    print(sys.argv[1].rsplit("/", 1)[-1], "differs:", d)
    sys.exit(1)
PY
  done
  [ $bad = 0 ] && echo "no difference"
  return $bad
}

cmd=${1:-}; shift || true
case $cmd in
  record) record "$@" ;;
  compare) compare "$@" ;;
  *) echo "usage: $0 record WBC OUT | compare WBC A B [TOL]" >&2; exit 2 ;;
esac
