#!/bin/bash
# Every CARMEN log in data/laser: import (the decided beam geometry and time rule), build
# its map from the logged poses, and replay its real scans with laser MCL from the true
# first pose on that map; prints one markdown row per log. Extra arguments go to
# `semloc run` (e.g. --set localization.filter.augmented.alpha_fast=0).
#   scripts/replay_real_logs.sh OUT_DIR [semloc run options...]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
semloc=${SEMLOC:-$root/build/bin/semloc}
out=${1:?usage: scripts/replay_real_logs.sh OUT_DIR [semloc run options...]}
shift
mkdir -p "$out"
echo "| log | beams, geometry rule | time rule | convergence (s) | mean (m) | p95 (m) | max (m) | frames > 1 m | real-time factor |"
echo "|---|---|---|---|---|---|---|---|---|"
for log in "$root"/data/laser/*-corrected.log.gz; do
  name=$(basename "$log" -corrected.log.gz)
  dir="$out/$name"
  rm -rf "$dir"
  mkdir -p "$dir"
  "$semloc" import carmen "$log" -o "$dir/ds" > "$dir/import.txt" 2> "$dir/import.err"
  "$semloc" map build "$dir/ds" -o "$dir/map.yaml" -q
  python3 - "$dir" <<'PY'
import json, math, sys
d = sys.argv[1]
meta = json.load(open(d + "/ds/meta.json"))
rows = [l.split() for l in open(d + "/ds/groundtruth.tum") if l.strip() and not l.startswith("#")]
t0, x, y = float(rows[0][0]), float(rows[0][1]), float(rows[0][2])
theta = 2 * math.atan2(float(rows[0][6]), float(rows[0][7]))
laser = meta["laser"]
span = float(rows[-1][0]) - t0
rate = (len(rows) - 1) / span if span > 0 else 1.0
fov = math.degrees(laser["angle_increment"] * (laser["beams"] - 1))
open(d + "/scenario.yaml", "w").write(f"""# Written by scripts/replay_real_logs.sh: the log's own map, its laser, the true first pose.
name: {d.rstrip('/').split('/')[-1]}
seed: 1
duration: {span + 1:.3f}
world: {{map: map.yaml}}
trajectory: {{waypoints: [[{x}, {y}], [{x + 0.5}, {y}]], speed: 0.3}}
sensors:
  odometry: {{rate: 20}}
  laser: {{rate: {rate:.6f}, fov_deg: {fov:.6f}, beams: {laser['beams']}, range_max: {laser['range_max']}, height: 0.3}}
localization: {{init: prior, prior: [{x}, {y}, {theta}], prior_sigma_xy: 0.5, prior_sigma_theta: 0.2}}
""")
PY
  "$semloc" run "$dir/scenario.yaml" --dataset "$dir/ds" -o "$dir/run" "$@" > "$dir/run.txt"
  python3 - "$dir" "$name" <<'PY'
import csv, json, sys
d, name = sys.argv[1], sys.argv[2]
m = json.load(open(d + "/run/metrics.json"))
e = [float(r["position_error_m"]) for r in csv.DictReader(open(d + "/run/errors.csv"))]
text = open(d + "/import.txt").read()
geometry = text.split("beam geometry: ")[1].split("\n")[0]
times = text.split("timestamps: ")[1].split("\n")[0].split(" (")[0]
beams = json.load(open(d + "/ds/meta.json"))["laser"]["beams"]
p = m["position_error_m"]
print(f"| {name} | {beams}, {geometry} | {times} | {m['convergence_time_s']} | {p['mean']:.3f} | {p['p95']:.3f} | "
      f"{max(e):.2f} | {sum(1 for x in e if x > 1.0)} / {len(e)} | {m['realtime_factor']:.0f} |")
PY
done
