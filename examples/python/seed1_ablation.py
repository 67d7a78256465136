#!/usr/bin/env python3
"""The seed-1 ablation from Python: semantic MCL on the classroom under the seed's
conditions (scenarios/classroom_seed1.yaml) with and without feature points, over seeds,
and a plot of each run's errors (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/seed1_ablation.py -o out/seed1_ablation.png
"""
import argparse
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import semloc  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=os.path.join(HERE, "..", "..", "scenarios", "classroom_seed1.yaml"))
    p.add_argument("--seeds", type=int, default=3)
    p.add_argument("--duration", type=float, default=None, help="seconds of each run (default: the scenario's)")
    p.add_argument("-o", "--output", default="seed1_ablation.png")
    a = p.parse_args()
    settings = {"feature points": "true", "raw boxes": "false"}
    results = {name: [] for name in settings}
    for seed in range(1, a.seeds + 1):
        for name, on in settings.items():
            overrides = ["seed=%d" % seed, "localization.feature_points=" + on]
            if a.duration:
                overrides.append("duration=%g" % a.duration)
            run = semloc.run(semloc.load_scenario(a.scenario, overrides))
            m = run["metrics"]
            results[name].append((run, m))
            after = m["orientation_error_rad"]["mean"]
            print("seed %d, %-14s orientation error %s rad, position error %s m, converged after %s s" % (
                seed, name, "%.4f" % after if after is not None else "none (never converged)",
                "%.3f" % m["position_error_m"]["mean"] if m["position_error_m"]["mean"] is not None else "none",
                m["convergence_time_s"]))
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(9, 7))
    for k, (name, runs) in enumerate(results.items()):
        run = runs[0][0]
        top.plot(run["t"], run["orientation_error"], label="%s (seed 1)" % name, color="C%d" % k, lw=0.8)
        # a run that never converged has no after-convergence figure: left out, and counted
        means = [m["orientation_error_rad"]["mean"] for _, m in runs if m["orientation_error_rad"]["mean"] is not None]
        left_out = len(runs) - len(means)
        bottom.bar(k, np.mean(means) if means else 0, yerr=np.std(means) if len(means) > 1 else 0, color="C%d" % k,
                   label="%s: %d seed(s)%s" % (name, len(means), ", %d unconverged left out" % left_out if left_out else ""))
    top.set(xlabel="t (s)", ylabel="orientation error (rad)", title="classroom under seed 1's conditions")
    top.legend()
    bottom.set(xticks=range(len(results)), xticklabels=list(results), ylabel="mean orientation error after convergence (rad)")
    bottom.legend()
    fig.tight_layout()
    fig.savefig(a.output, dpi=100)
    print("wrote", a.output)


if __name__ == "__main__":
    main()
