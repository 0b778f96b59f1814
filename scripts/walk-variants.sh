#!/usr/bin/env bash
# Walks of 1.0 m at other step lengths and timings, compiled and played with the walking
# feedback (docs/results/walk.md): prints one markdown row per variant.
# Usage: bash scripts/walk-variants.sh [path/to/wbc]
set -euo pipefail
cd "$(dirname "$0")/.."
WBC=${1:-target/release/wbc}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
echo "| step length [m] | step [s] | double support [s] | first foot | fell | worst landing error [m] | least ZMP margin by step [m] |"
echo "|---|---|---|---|---|---|---|"
while read -r length step ds first; do
  task="$dir/w.toml"
  sed -e "s/^step_length_m = .*/step_length_m = $length\nfirst_foot = \"$first\"/" \
      -e "s/^step_s = .*/step_s = $step/" \
      -e "s/^double_support_s = .*/double_support_s = $ds/" \
      -e "s|^model = .*|model = \"$PWD/models/hrp4.xml\"|" tasks/walk_1m.toml > "$task"
  if ! "$WBC" compile "$task" -o "$dir/w.mcap" > /dev/null 2> "$dir/err"; then
    echo "| $length | $step | $ds | $first | refused: $(tr '\n' ' ' < "$dir/err") | | |"
    continue
  fi
  "$WBC" play "$dir/w.mcap" --json > "$dir/s.json" 2> /dev/null || true
  python3 - "$dir/s.json" "$length" "$step" "$ds" "$first" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
fell = f"at {s['fall_time_s']:.2f} s" if s.get("fell") else "no"
err = s.get("walk_landing_error_max_m")
margins = [m for m in s.get("walk_step_zmp_margin_min_m", [])]
least = min((m for m in margins if m is not None), default=None)
fmt = lambda v: "—" if v is None else f"{v:.4f}"
print(f"| {' | '.join(sys.argv[2:6])} | {fell} | {fmt(err)} | {fmt(least)} |")
PY
done <<'VARIANTS'
0.15 0.8 0.2 right
0.10 1.0 0.3 right
0.20 0.8 0.2 right
0.20 0.7 0.2 left
0.15 0.6 0.15 left
0.15 0.5 0.1 right
0.25 0.8 0.2 right
0.30 1.0 0.3 right
VARIANTS
