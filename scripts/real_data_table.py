#!/usr/bin/env python3
"""The real-data table: every CARMEN log in data/laser, replayed with laser MCL.

For each log: `semloc import carmen` (the decided beam geometry and time rule), `semloc
map build` from the logged poses, a scenario that localizes in that map with the log's
laser; then `semloc run --dataset` on the real scans for each initialisation x sensor
model x seed, and one markdown row per (log, initialisation, model) with the figures
over the seeds.

  scripts/real_data_table.py OUT_DIR [--seeds N] [--inits prior,global]
                             [--models field,unknown,beam] [--set key=value ...]

Initialisations: `prior` (the true first pose, 0.5 m / 0.2 rad) and `global` (uniform
over the map's free space with --global-particles, default 50 000, for the first scan;
then the filter's own count). Models: `field` (the likelihood field, the default),
`unknown` (the field with unknown space), `beam` (the ray-cast beam model). Extra --set
options go to every run.
"""
import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SEMLOC = os.environ.get("SEMLOC", os.path.join(ROOT, "build", "bin", "semloc"))
MODELS = {
    "field": [],
    "unknown": ["localization.filter.laser.unknown_space=true"],
    "beam": ["localization.filter.laser.model=beam"],
}


def run(args, **kw):
    r = subprocess.run([SEMLOC] + args, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f"semloc {' '.join(args)} failed ({r.returncode}):\n{r.stderr}")
    return r.stdout


def prepare(log, out):
    """Import, map and scenario of one log; returns (name, dir, import summary)."""
    name = os.path.basename(log).replace("-corrected.log.gz", "")
    d = os.path.join(out, name)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    summary = run(["import", "carmen", log, "-o", os.path.join(d, "ds")])
    run(["map", "build", os.path.join(d, "ds"), "-o", os.path.join(d, "map.yaml"), "-q"])
    meta = json.load(open(os.path.join(d, "ds", "meta.json")))
    rows = [l.split() for l in open(os.path.join(d, "ds", "groundtruth.tum")) if l.strip() and not l.startswith("#")]
    t0, x, y = float(rows[0][0]), float(rows[0][1]), float(rows[0][2])
    theta = 2 * math.atan2(float(rows[0][6]), float(rows[0][7]))
    laser = meta["laser"]
    span = float(rows[-1][0]) - t0
    rate = (len(rows) - 1) / span if span > 0 else 1.0
    fov = math.degrees(laser["angle_increment"] * (laser["beams"] - 1))
    with open(os.path.join(d, "scenario.yaml"), "w") as f:
        f.write(f"""# Written by scripts/real_data_table.py: the log's own map, its laser, the true first pose.
name: {name}
seed: 1
duration: {span + 1:.3f}
world: {{map: map.yaml}}
trajectory: {{waypoints: [[{x}, {y}], [{x + 0.5}, {y}]], speed: 0.3}}
sensors:
  odometry: {{rate: 20}}
  laser: {{rate: {rate:.6f}, fov_deg: {fov:.6f}, beams: {laser['beams']}, range_max: {laser['range_max']}, height: 0.3}}
localization: {{init: prior, prior: [{x}, {y}, {theta}], prior_sigma_xy: 0.5, prior_sigma_theta: 0.2}}
""")
    return name, d, summary


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("out")
    p.add_argument("--seeds", type=int, default=5)
    p.add_argument("--inits", default="prior,global")
    p.add_argument("--models", default="field,unknown,beam")
    p.add_argument("--global-particles", type=int, default=50000)
    p.add_argument("--set", action="append", default=[], dest="sets")
    a = p.parse_args()
    logs = sorted(os.path.join(ROOT, "data", "laser", f) for f in os.listdir(os.path.join(ROOT, "data", "laser"))
                  if f.endswith("-corrected.log.gz"))
    print("| log | beams, time rule | init | model | converged | convergence (s) | mean (m) | p95 (m) | max (m) |"
          " lost frames | frames > 1 m | real-time factor |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for log in logs:
        name, d, summary = prepare(log, a.out)
        beams = json.load(open(os.path.join(d, "ds", "meta.json")))["laser"]["beams"]
        times = summary.split("timestamps: ")[1].split("\n")[0].split(" (")[0]
        for init in a.inits.split(","):
            for model in a.models.split(","):
                sets = MODELS[model] + a.sets
                if init == "global":
                    sets = sets + ["localization.init=global",
                                   f"localization.filter.initial_particles={a.global_particles}"]
                runs = []
                for seed in range(1, a.seeds + 1):
                    o = os.path.join(d, f"{init}_{model}_{seed}")
                    args = ["run", os.path.join(d, "scenario.yaml"), "--dataset", os.path.join(d, "ds"), "-o", o, "-q",
                            "--set", f"seed={seed}"]
                    for s in sets:
                        args += ["--set", s]
                    run(args)
                    runs.append(json.load(open(os.path.join(o, "metrics.json"))))
                done = [m for m in runs if m["convergence_time_s"] is not None]
                def mean_of(f):
                    v = [f(m) for m in done]
                    return f"{statistics.mean(v):.3f}" if v else "–"
                conv = f"{statistics.mean(m['convergence_time_s'] for m in done):.1f}" if done else "–"
                worst = f"{max(m['position_error_m']['max'] for m in done):.2f}" if done else "–"
                lost = sum(m["lost_frames"] for m in done)
                far = sum(m["frames_over_1m"] for m in done)
                frames = sum(m["position_error_m"]["frames"] + m["lost_frames"] for m in done)
                rtf = statistics.median(m["realtime_factor"] for m in runs)
                print(f"| {name} | {beams}, {times} | {init} | {model} | {len(done)}/{len(runs)} | {conv} | "
                      f"{mean_of(lambda m: m['position_error_m']['mean'])} | "
                      f"{mean_of(lambda m: m['position_error_m']['p95'])} | {worst} | {lost} / {frames} | "
                      f"{far} | {rtf:.0f} |", flush=True)


if __name__ == "__main__":
    main()
