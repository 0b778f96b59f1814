#!/usr/bin/env bash
# Plays the thesis's kick (§6.1.1, Figs. 11–12) against MuJoCo by the RMC and by IK only:
# the bundled tasks/kick.toml (the CoM's shift planned by preview control) and the same with
# a minimum-jerk CoM shift (`shift = "min_jerk"`). Plots and storyboards into
# docs/results/kick-play/, summaries into target/kick-play/*.json. docs/results/kick-play.md
# quotes these numbers. Run from the repository root after `make build`.
set -euo pipefail
W=./target/release/wbc
OUT=target/kick-play
FIG=docs/results/kick-play
mkdir -p "$OUT" "$FIG"

"$W" compile tasks/kick.toml -o "$OUT/kick.mcap" > /dev/null
sed -e 's/^shift_s = \(.*\)/shift_s = \1\nshift = "min_jerk"/' \
    -e 's/^name = "kick"/name = "kick_min_jerk"/' \
    -e "s|^kind = \"kick\"|kind = \"kick\"\nmodel = \"$PWD/models/hrp4.xml\"|" \
    tasks/kick.toml > "$OUT/kick_min_jerk.toml"
"$W" compile "$OUT/kick_min_jerk.toml" -o "$OUT/kick_min_jerk.mcap" > /dev/null

for task in kick kick_min_jerk; do
  for method in rmc ik-only; do
    name="${task}_${method}"
    "$W" play "$OUT/$task.mcap" --method "$method" --log "$OUT/$name.log.mcap" --json \
      --storyboard "$FIG/storyboard_$name.png" --size 320x240 > "$OUT/$name.json"
    "$W" plot "$OUT/$name.log.mcap" -o "$FIG/$name.svg" --width 900 --height 820
    python3 - "$OUT/$name.json" "$name" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
r = lambda v: [round(x, 4) for x in v] if isinstance(v, list) else round(v, 4) if isinstance(v, float) else v
keys = ('fell', 'kick_zmp_deflection_after_m', 'kick_zmp_deflection_single_support_m',
        'kick_zmp_off_plan_max_m', 'zmp_margin_min_m', 'zmp_at_edge_s', 'kick_com_error_max_m',
        'kick_swing_foot_error_max_m', 'kick_waist_yaw_max_deg', 'kick_waist_tilt_max_deg',
        'controller_us_p50', 'realtime_factor')
print(sys.argv[2], {k: r(d[k]) for k in keys})
PY
  done
done
