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

# The headline micro-benchmarks (docs/performance.md), their unit of work and the clock
# that times them: "cpu" (the default; a hand-timed row's own time) or "wall" (the
# threaded dataset rows, whose writer packs on a second thread). A benchmark one build
# does not have is recorded as absent there, with no ratio.
MICRO = [
    ("BM_MclUpdate/particles:10000/obs:10/objects:100/threads:1", "semantic update, 10 000 x 10 x 100", "cpu"),
    ("BM_LaserMclUpdate/particles:10000/beams:60/threads:1", "likelihood field, 10 000 x 60 beams", "cpu"),
    ("BM_MclPredictImu/2000", "IMU predict, 2 000 particles", "cpu"),
    ("BM_MclResample/10000", "resampling, 10 000 particles", "cpu"),
    ("BM_CameraDetections", "camera detections, a classroom frame", "cpu"),
    ("BM_FeatureObservations", "feature observations, a classroom frame (858 points)", "cpu"),
    ("BM_LineOfSight/grid:1", "the lines of sight to a frame's feature points", "cpu"),
    ("BM_SimulateClassroom/iterations:3", "simulating the classroom's 180 s, every sensor", "cpu"),
    ("BM_DatasetWrite/1/iterations:3", "writing the classroom's 180 s as sensors.bin", "wall"),
    ("BM_DatasetRead/1/iterations:3", "replaying the classroom's sensors.bin", "wall"),
]
# Whole runs: simulation + pipeline + outputs, wall time of the process. "one core" runs
# under taskset -c 0 (the read-ahead thread shares that core).
RUNS = [
    ("start-up (semloc --help)", [], ["--help"]),
    ("classroom", [], ["run", "scenarios/classroom.yaml", "-q"]),
    ("classroom on one core", ["taskset", "-c", "0"], ["run", "scenarios/classroom.yaml", "-q"]),
    ("freiburg_079", [], ["run", "scenarios/freiburg_079.yaml", "-q"]),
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


def micro(build_dir, name, clock, repetitions):
    """The median's seconds per iteration, or None when the build has no such benchmark."""
    with tempfile.NamedTemporaryFile(suffix=".json") as out:
        # The suffixes Google Benchmark adds for the timing mode, which changed at 247f296.
        subprocess.run([os.path.join(build_dir, "bin", "semloc_micro_benchmarks"),
                        "--benchmark_filter=^" + name + "(/process_time)?(/real_time|/manual_time)?$",
                        "--benchmark_repetitions=" + str(repetitions), "--benchmark_report_aggregates_only=true",
                        "--benchmark_out=" + out.name, "--benchmark_out_format=json"],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
        text = open(out.name).read()
        rows = json.loads(text)["benchmarks"] if text.strip() else []
    med = [r for r in rows if r.get("aggregate_name") == "median"]
    if not med:
        return None
    scale = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}[med[0]["time_unit"]]
    # A hand-timed row's own time is its real_time (its CPU time includes what it leaves
    # out); every other row's is its CPU time unless it is timed by the wall clock.
    wall = clock == "wall" or "/manual_time" in med[0]["name"]
    return med[0]["real_time" if wall else "cpu_time"] * scale


def whole_run(build_dir, prefix, args):
    with tempfile.TemporaryDirectory() as out:
        output = ["-o", os.path.join(out, "run")] if args and args[0] == "run" else []
        start = time.perf_counter()
        subprocess.run(prefix + [os.path.join(build_dir, "bin", "semloc")] + args + output,
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=ROOT)
        return time.perf_counter() - start


def markdown(record):
    """The record as docs/performance.md's table, with the command and the commits."""
    head, base = record["commit"], record["baseline_commit"]
    m = record["machine"]
    lines = [f"Recorded {record['date'][:10]} by `scripts/bench-record.sh --baseline {base} --markdown "
             f"docs/performance.md` at {head}{' (uncommitted changes)' if record['dirty'] else ''}: "
             f"{m['cores']} cores ({m['cpu']}), {m['compiler']}; medians of {record['repetitions']} repetitions, "
             "each build's measured alternately with the other's.", "",
             f"| figure | unit | {head} | {base} | new / baseline |", "|---|---|---|---|---|"]
    for r in record["rows"]:
        fmt = lambda v: "—" if v is None else f"{v:.4g}"
        ratio = "—" if r["ratio_new_over_baseline"] is None else f"{r['ratio_new_over_baseline']:.3f}"
        if r["name"] in record["regressions_over_10_percent"]:
            ratio += " **slower**"
        lines.append(f"| {r['what']} | {r['unit']} | {fmt(r['new'])} | {fmt(r['baseline'])} | {ratio} |")
    return "\n".join(lines) + "\n"


def replace_block(path, text):
    """Writes text between path's <!-- record --> and <!-- /record --> markers."""
    doc = open(path, encoding="utf-8").read()
    begin, end = "<!-- record -->\n", "<!-- /record -->"
    i, j = doc.find(begin), doc.find(end)
    if i < 0 or j < i:
        raise SystemExit(f"bench-record: {path}: no '<!-- record -->' ... '<!-- /record -->' block")
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(doc[: i + len(begin)] + text + doc[j:])
    os.replace(tmp, path)


def main():
    p = argparse.ArgumentParser(prog="scripts/bench-record.sh")
    p.add_argument("--baseline", help="commit to compare against (default: the newest record's, else HEAD~1)")
    p.add_argument("--repetitions", type=int, default=5)
    p.add_argument("-o", "--output", help="record file (default: bench/records/COMMIT.json)")
    p.add_argument("--markdown", metavar="FILE",
                   help="also write the table between FILE's <!-- record --> and <!-- /record --> markers")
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
    median = lambda v: None if None in v else statistics.median(v)
    for name, what, clock in MICRO:
        t = {k: [] for k in builds}
        for _ in range(2):  # alternate, twice, each with its own repetitions
            for k, d in builds.items():
                t[k].append(micro(d, name, clock, a.repetitions))
        if t["new"][0] is None:
            raise SystemExit(f"bench-record: no benchmark matched {name} in this tree")
        rows.append({"name": name, "what": what, "unit": ("wall" if clock == "wall" else "CPU") + " s per iteration",
                     "new": median(t["new"]), "baseline": median(t["baseline"])})
    for what, prefix, args in RUNS:
        t = {k: [] for k in builds}
        for _ in range(a.repetitions):
            for k, d in builds.items():
                t[k].append(whole_run(d, prefix, args))
        rows.append({"name": " ".join(prefix + ["semloc"] + args), "what": what + (" whole run" if args[0] == "run" else ""),
                     "unit": "wall s", "new": median(t["new"]), "baseline": median(t["baseline"])})
    regressions = []
    for r in rows:
        r["ratio_new_over_baseline"] = None if r["baseline"] is None else r["new"] / r["baseline"]
        if r["ratio_new_over_baseline"] is not None and r["ratio_new_over_baseline"] > REGRESSION:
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
    table = markdown(record)
    print(table, end="")
    print(f"bench-record: wrote {os.path.relpath(out, ROOT)}", file=sys.stderr)
    if a.markdown:
        replace_block(a.markdown, table)
        print(f"bench-record: wrote the table into {a.markdown}", file=sys.stderr)
    return 3 if regressions else 0


if __name__ == "__main__":
    sys.exit(main())
