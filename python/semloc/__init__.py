"""semloc from Python: scenarios, simulated streams and datasets as numpy arrays, runs of
semloc's methods or of your own localizer scored by semloc's evaluator (docs/python.md).

    import semloc
    s = semloc.load_scenario("scenarios/classroom.yaml", ["duration=30"])
    run = semloc.run(s)                        # the scenario's method
    run["position_error"], run["metrics"]["convergence_time_s"]

    class Still(semloc.Localizer):
        reads = ("odometry",)
        def process(self, frame):
            return 1.2, 1.2, 0.0               # x, y, theta[, localized]
    mine = semloc.run(s, localizer=Still())
"""
import csv
import json
import os

import numpy as np

from ._semloc import (Frame, InputError, Scenario, load_scenario, read_dataset, simulate,  # noqa: F401
                      write_dataset)
from . import _semloc

__all__ = ["Frame", "InputError", "Localizer", "Scenario", "load_scenario", "read_dataset", "read_sweep", "run",
           "simulate", "write_dataset"]


class Localizer:
    """A localization method in Python. Subclass it and define process(frame), which
    returns (x, y, theta) or (x, y, theta, localized) for each frame (a semloc.Frame:
    t, imu, odometry, detections, scan; valid during the call only). `reads` names the
    streams it reads, which a live run simulates: "detections", "features", "images",
    "imu", "odometry", "laser"."""

    reads = ("detections", "imu", "odometry", "laser")

    def process(self, frame):
        raise NotImplementedError("a semloc.Localizer defines process(frame)")


def run(scenario, dataset="", localizer=None):
    """Runs the scenario (live, or on the recorded dataset) with its localization method,
    or with localizer; returns a dict of numpy arrays -- t, estimate (x, y, theta), truth
    (t, x, y, z, yaw), position_error, orientation_error, localized -- with stages (the
    per-stage timings) and metrics (what metrics.json holds)."""
    if localizer is None:
        return _semloc.run(scenario, dataset)
    return _semloc.run(scenario, dataset, localizer, list(getattr(localizer, "reads", Localizer.reads)),
                       "python:" + type(localizer).__name__)


def read_sweep(directory):
    """A sweep's results: {"results": {column: numpy array or list}, "summary": summary.json}."""
    with open(os.path.join(directory, "results.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    columns = {}
    for key in (rows[0].keys() if rows else []):
        values = [r[key] for r in rows]
        try:
            columns[key] = np.array([float(v) for v in values])
        except ValueError:
            columns[key] = values
    summary_path = os.path.join(directory, "summary.json")
    summary = json.load(open(summary_path)) if os.path.exists(summary_path) else None
    return {"results": columns, "summary": summary}
