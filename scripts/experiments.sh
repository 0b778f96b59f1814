#!/usr/bin/env bash
# Plays the thesis's experiments (§6.2, §6.3) against MuJoCo and writes their plots to
# docs/results/experiments/ and their summaries to target/experiments/*.json.
# docs/results/experiments.md quotes these numbers. Run from the repository root after
# `make build`.
set -euo pipefail
W=./target/release/wbc
OUT=target/experiments
FIG=docs/results/experiments
mkdir -p "$OUT" "$FIG"

PLOTS=" push_box_10kg pull_fridge_door pull_fridge_door_conventional pull_fridge_door_3kgf pull_fridge_door_3kgf_conventional push_box_20kg_vs_20 push_box_20kg_vs_inf push_box_10kg_vs_30_no_limit push_box_10kg_vs_30_limit push_force_sensor_10kg "

run() { # name task play-args...
  local name=$1 task=$2; shift 2
  "$W" play "$OUT/$task.mcap" --log "$OUT/$name.log.mcap" --json "$@" > "$OUT/$name.json" || true
  if [[ $PLOTS == *" $name "* ]]; then
    "$W" plot "$OUT/$name.log.mcap" -o "$FIG/$name.svg" --width 900 --height 820
  fi
  python3 -c "import json,sys; d=json.load(open('$OUT/$name.json')); print('$name', {k: d[k] for k in ('fell','object_displacement_m','zmp_margin_min_m','gzmp_margin_min_m','zmp_at_edge_s','hand_force_peak_n','hand_acc_peak_mps2','speed_limited_cycles','rmc_clamped','unreachable_cycles','door_angle_deg','door_open_30deg_at_s','sensor_force_peak_n','sensor_force_reached_at_s','fall_reason','force_ratio','force_tracking_rms_n','force_chatter_n','zmp_deviation_max_m','distance_ratio','object_settled_at_s')})"
}

for t in push_box_10kg push_box_20kg pull_fridge_door push_force_sensor_10kg; do
  "$W" compile "tasks/$t.toml" -o "$OUT/$t.mcap" > /dev/null
done
for k in 30 40 50; do
  "$W" compile "tasks/push_heavy_${k}kg.toml" -o "$OUT/push_heavy_${k}kg.mcap" --allow-infeasible > /dev/null 2>&1
done
# The thesis's limiter horizon, t = 1 s (§6.3.2), for its limiter experiment (the default is
# the move's time over 8).
sed -e 's/^\[phases\]/[limiter]\nhorizon_s = 1.0\n\n[phases]/' \
    -e "s|^model = .*|model = \"$PWD/models/hrp4.xml\"|" tasks/push_box_10kg.toml > "$OUT/push_box_10kg_t1.toml"
"$W" compile "$OUT/push_box_10kg_t1.toml" -o "$OUT/push_box_10kg_t1.mcap" > /dev/null 2>&1
# The fridge with a latch twice the thesis's (3 kgf), planned for it.
sed -e 's/^force_n = .*/force_n = 29.42/' \
    -e "s|^model = .*|model = \"$PWD/models/hrp4.xml\"|" tasks/pull_fridge_door.toml > "$OUT/pull_fridge_door_3kgf.toml"
"$W" compile "$OUT/pull_fridge_door_3kgf.toml" -o "$OUT/pull_fridge_door_3kgf.mcap" > /dev/null 2>&1

run push_box_10kg push_box_10kg
run pull_fridge_door pull_fridge_door
run pull_fridge_door_conventional pull_fridge_door --conventional
run pull_fridge_door_3kgf pull_fridge_door_3kgf --latch-force 29.42
run pull_fridge_door_3kgf_conventional pull_fridge_door_3kgf --latch-force 29.42 --conventional
for m in 10 20 30 inf; do run "push_box_20kg_vs_${m}" push_box_20kg --object-mass "$m"; done
run push_box_10kg_vs_30_no_limit push_box_10kg_t1 --object-mass 30 --no-speed-limit --play-to-end
run push_box_10kg_vs_30_limit push_box_10kg_t1 --object-mass 30 --play-to-end
run push_box_10kg_t1 push_box_10kg_t1
run push_force_sensor_10kg push_force_sensor_10kg --scene force_sensor
for k in 30 40 50; do run "push_heavy_${k}kg" "push_heavy_${k}kg" --no-speed-limit; done
for k in 30 40 50; do run "push_heavy_${k}kg_to_end" "push_heavy_${k}kg" --no-speed-limit --play-to-end; done
