"""scripts/bench-record.sh: see that script for what it does and how to call it."""
import argparse
import glob
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

# The headline micro-benchmarks (docs/performance.md) and their unit of work.
MICRO = [
    ("BM_MclUpdate/particles:10000/obs:10/objects:100/threads:1", "semantic update, 10 000 x 10 x 100"),
    ("BM_LaserMclUpdate/particles:10000/beams:60/threads:1", "likelihood field, 10 000 x 60 beams"),
    ("BM_MclPredictImu/2000", "IMU predict, 2 000 particles"),
    ("BM_MclResample/10000", "resampling, 10 000 particles"),
]
# Whole runs: simulation + pipeline + outputs, wall time of the process.
RUNS = [
    ("classroom", ["run", "scenarios/classroom.yaml", "-q"]),
    ("freiburg_079", ["run", "scenarios/freiburg_079.yaml", "-q"]),
]
REGRESSION = 1.10


def sh(cmd, **kw):
    return subprocess.run(cmd, check=True, text=True, capture_output=True, **kw).stdout


def machine():
    cpu = ""
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    compiler = sh(["c++", "--version"]).splitlines()[0]
    return {"cpu": cpu, "cores": os.cpu_count(), "kernel": platform.release(), "compiler": compiler,
            "python": platform.python_version()}


def build(src, build_dir):
    subprocess.run(["cmake", "-S", src, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release", "-DSEMLOC_BUILD_TESTS=OFF"],
                   check=True, stdout=subprocess.DEVNULL)
    subprocess.run(["cmake", "--build", build_dir, "-j", str(os.cpu_count() or 2), "--target", "semloc",
                    "semloc_micro_benchmarks"], check=True, stdout=subprocess.DEVNULL)


def micro(build_dir, name, repetitions):
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        # The suffix Google Benchmark adds for the timing mode, which changed at 247f296.
        subprocess.run([os.path.join(build_dir, "bin", "semloc_micro_benchmarks"),
                        "--benchmark_filter=^" + name + "(/real_time|/manual_time|/process_time)?$",
                        "--benchmark_repetitions=" + str(repetitions), "--benchmark_report_aggregates_only=true",
                        "--benchmark_out=" + out.name, "--benchmark_out_format=json"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
        text = open(out.name).read()
        if not text.strip():
            raise SystemExit(f"bench-record: {build_dir}: no benchmark matched {name}")
        rows = json.loads(text)["benchmarks"]
    med = [r for r in rows if r.get("aggregate_name") == "median"]
    if not med:
        raise SystemExit("bench-record: no benchmark matched " + name)
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[med[0]["time_unit"]]
    # A hand-timed row's own time is its real_time (its CPU time includes what it leaves
    # out); every other row's is its CPU time.
    return med[0]["real_time" if "/manual_time" in med[0]["name"] else "cpu_time"] * scale


def whole_run(build_dir, args):
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        subprocess.run([os.path.join(build_dir, "bin", "semloc")] + args + ["-o", os.path.join(out, "run")],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
        return time.perf_counter() - start


def main():
    p = argparse.ArgumentParser(prog="scripts/bench-record.sh")
    p.add_argument("--baseline", help="commit to compare against (default: the newest record's, else HEAD~1)")
    p.add_argument("--repetitions", type=int, default=5)
    p.add_argument("-o", "--output", help="record file (default: bench/records/COMMIT.json)")
    a = p.parse_args()
    head = sh(["git", "-C", ROOT, "rev-parse", "--short=7", "HEAD"]).strip()
    dirty = sh(["git", "-C", ROOT, "status", "--porcelain", "--untracked-files=no"]).strip() != ""
    records = sorted(glob.glob(os.path.join(ROOT, "bench", "records", "*.json")), key=os.path.getmtime)
    baseline = a.baseline
    if not baseline:
        baseline = json.load(open(records[-1]))["commit"] if records else "HEAD~1"
    baseline = sh(["git", "-C", ROOT, "rev-parse", "--short=7", baseline]).strip()
    work = os.path.join(ROOT, "build-bench")
    os.makedirs(work, exist_ok=True)
    base_src = os.path.join(work, "src-" + baseline)
    if not os.path.isdir(base_src):
        subprocess.run(["git", "-C", ROOT, "worktree", "add", "--detach", base_src, baseline], check=True,
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    print(f"bench-record: building {head}{'+' if dirty else ''} and the baseline {baseline}", file=sys.stderr)
    build(ROOT, os.path.join(work, "new"))
    build(base_src, os.path.join(work, "base-" + baseline))
    builds = {"new": os.path.join(work, "new"), "baseline": os.path.join(work, "base-" + baseline)}
    rows = []
    for name, what in MICRO:
        t = {k: [] for k in builds}
        for _ in range(2):  # alternate, twice, each with its own repetitions
            for k, d in builds.items():
                t[k].append(micro(d, name, a.repetitions))
        rows.append({"name": name, "what": what, "unit": "s per iteration",
                     "new": statistics.median(t["new"]), "baseline": statistics.median(t["baseline"])})
    for name, args in RUNS:
        t = {k: [] for k in builds}
        for _ in range(a.repetitions):
            for k, d in builds.items():
                t[k].append(whole_run(d, args))
        rows.append({"name": "semloc " + " ".join(args), "what": name + " whole run", "unit": "wall s",
                     "new": statistics.median(t["new"]), "baseline": statistics.median(t["baseline"])})
    regressions = []
    for r in rows:
        r["ratio_new_over_baseline"] = r["new"] / r["baseline"]
        if r["ratio_new_over_baseline"] > REGRESSION:
            regressions.append(r["name"])
    record = {"commit": head, "dirty": dirty, "baseline_commit": baseline, "date": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
              "machine": machine(), "repetitions": a.repetitions, "rows": rows, "regressions_over_10_percent": regressions}
    out = a.output or os.path.join(ROOT, "bench", "records", head + ".json")
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(record, f, indent=1)
        f.write("\n")
    os.replace(tmp, out)
    print(f"| figure | {head} | {baseline} | new / baseline |\n|---|---|---|---|")
    for r in rows:
        flag = "  **slower**" if r["name"] in regressions else ""
        print(f"| {r['what']} ({r['unit']}) | {r['new']:.4g} | {r['baseline']:.4g} | {r['ratio_new_over_baseline']:.3f}{flag} |")
    print(f"bench-record: wrote {os.path.relpath(out, ROOT)}", file=sys.stderr)
    return 3 if regressions else 0


if __name__ == "__main__":
    sys.exit(main())
