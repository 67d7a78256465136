"""semloc from Python (ctest python.pytest): a scenario's streams as numpy arrays, a built-in
method's run and a Python localizer's, scored by the same evaluator; datasets written
and read back; a sweep's results."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

import semloc

SOURCE = os.environ.get("SEMLOC_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
CLASSROOM = os.path.join(SOURCE, "scenarios", "classroom.yaml")


def test_a_scenario_loads_with_overrides_and_bad_input_is_an_input_error():
    s = semloc.load_scenario(CLASSROOM, ["duration=12", "seed=4"])
    assert (s.name, s.seed, s.duration) == ("classroom", 4, 12)
    with pytest.raises(semloc.InputError, match="duration"):
        semloc.load_scenario(CLASSROOM, ["duration=-1"])
    with pytest.raises(ValueError):  # InputError is a ValueError
        semloc.load_scenario(os.path.join(SOURCE, "no_such.yaml"))


def test_simulate_gives_every_stream_as_arrays():
    s = semloc.load_scenario(CLASSROOM, ["duration=4"])
    d = semloc.simulate(s)
    frames = len(d["frame_t"])
    assert frames == 61  # 4 s at the camera's 15 Hz, both ends
    assert d["truth"].shape == (frames, 5)
    np.testing.assert_allclose(d["truth"][:, 0], d["frame_t"])
    assert d["imu"].shape[1] == 7 and abs(len(d["imu"]) - 4 * 200) <= 10  # 200 Hz
    # gravity on the accelerometer's z, about 9.8 m/s^2 on average
    assert 9.0 < d["imu"][:, 6].mean() < 10.6
    boxes = d["detections"]
    assert boxes.shape[1] == 7 and len(boxes) > 10 * frames  # about 15 boxes a frame
    assert set(d["classes"]) <= {"door", "window", "board", "table", "chair"}
    assert d["laser"].shape[0] == len(d["scan_frame"]) > 30  # 10 Hz


def test_a_built_in_run_gives_per_frame_errors_and_the_metrics():
    s = semloc.load_scenario(CLASSROOM, ["duration=30", "localization.filter.particles=1500"])
    r = semloc.run(s)
    n = len(r["t"])
    assert n == 451
    assert r["estimate"].shape == (n, 3) and r["truth"].shape == (n, 5)
    e = np.hypot(r["estimate"][:, 0] - r["truth"][:, 1], r["estimate"][:, 1] - r["truth"][:, 2])
    np.testing.assert_allclose(e, r["position_error"], atol=1e-12)
    m = r["metrics"]
    assert m["method"] == "semantic" and m["frames"] == n and m["schema_version"] == 1
    assert m["convergence_time_s"] is not None and m["position_error_m"]["mean"] < 0.5
    assert "mcl_update" in r["stages"] and r["stages"]["mcl_update"]["count"] == n
    again = semloc.run(s)  # the same seed, the same estimates
    np.testing.assert_array_equal(again["estimate"], r["estimate"])


class DeadReckoningIMU(semloc.Localizer):
    """Integrates the gyro's yaw rate from the known start; stands still (a localizer
    that is scored, not a good one)."""

    reads = ("imu",)

    def __init__(self):
        self.theta = 0.0
        self.frames = 0

    def process(self, frame):
        imu = frame.imu
        if len(imu) > 1:
            self.theta += float(np.sum(imu[1:, 3] * np.diff(imu[:, 0])))
        self.frames += 1
        return 1.2, 1.2, self.theta, self.frames > 3


def test_a_python_localizer_runs_and_is_scored_by_the_same_evaluator():
    s = semloc.load_scenario(CLASSROOM, ["duration=20"])
    mine = DeadReckoningIMU()
    r = semloc.run(s, localizer=mine)
    n = len(r["t"])
    assert mine.frames == n == 301
    np.testing.assert_allclose(r["estimate"][:, :2], np.full((n, 2), 1.2))
    e = np.hypot(1.2 - r["truth"][:, 1], 1.2 - r["truth"][:, 2])
    np.testing.assert_allclose(r["position_error"], e, atol=1e-12)
    m = r["metrics"]
    assert m["method"] == "python:DeadReckoningIMU" and m["features"] == "python"
    assert m["whole_run"]["lost_frames"] == 3  # the first three frames said they were lost
    assert m["simulated_streams"] == "imu"  # only what it reads was simulated
    assert r["stages"]["python"]["count"] == n


def test_an_exception_in_process_reaches_the_caller():
    class Broken(semloc.Localizer):
        reads = ("odometry",)

        def process(self, frame):
            raise RuntimeError("broken localizer")

    s = semloc.load_scenario(CLASSROOM, ["duration=2"])
    with pytest.raises(RuntimeError, match="broken localizer"):
        semloc.run(s, localizer=Broken())


def test_a_dataset_written_in_either_format_reads_back_the_same(tmp_path):
    s = semloc.load_scenario(CLASSROOM, ["duration=3"])
    live = semloc.simulate(s)
    for fmt in ("csv", "binary"):
        d = str(tmp_path / fmt)
        assert semloc.write_dataset(CLASSROOM, d, ["duration=3"], format=fmt) == 0
        back = semloc.read_dataset(d)
        np.testing.assert_allclose(back["frame_t"], live["frame_t"], atol=1e-6)
        np.testing.assert_allclose(back["truth"][:, 1:3], live["truth"][:, 1:3], atol=1e-6)
        assert back["detections"].shape == live["detections"].shape
        np.testing.assert_allclose(back["imu"], live["imu"], atol=1e-6)
        assert back["laser"].shape == live["laser"].shape
    replay = semloc.run(s, dataset=str(tmp_path / "binary"))
    assert len(replay["t"]) == len(live["frame_t"])


def test_a_sweeps_results_read_as_columns(tmp_path):
    sweep = tmp_path / "s.yaml"
    sweep.write_text("name: py\nscenarios: [%s]\nseeds: 2\nset: {duration: 15, localization.filter.particles: 500}\n"
                     % CLASSROOM)
    binary = os.environ.get("SEMLOC_BINARY", os.path.join(SOURCE, "build", "bin", "semloc"))
    subprocess.run([binary, "sweep", str(sweep), "-q", "-j", "2", "-o", str(tmp_path / "out")], check=True)
    results = semloc.read_sweep(str(tmp_path / "out"))
    cols = results["results"]
    assert list(cols["seed"]) == [1.0, 2.0]
    assert all(math.isfinite(v) for v in cols["whole_run_position_error_mean_m"])
    assert results["summary"]["schema_version"] == 1


def test_the_example_ablation_script_runs_and_plots(tmp_path):
    script = os.path.join(SOURCE, "examples", "python", "seed1_ablation.py")
    out = tmp_path / "ablation.png"
    done = subprocess.run([sys.executable, script, "--seeds", "1", "--duration", "20",
                           "-o", str(out)], check=True, capture_output=True, text=True)
    assert "seed 1, feature points" in done.stdout and "seed 1, raw boxes" in done.stdout
    assert out.stat().st_size > 10000


def test_the_own_detector_recipe(tmp_path):
    """docs/own-detector.md's three steps: images, the colour detector's boxes, a replay."""
    binary = os.environ.get("SEMLOC_BINARY", os.path.join(SOURCE, "build", "bin", "semloc"))
    data, run = str(tmp_path / "own_detector"), str(tmp_path / "own_detector_run")
    subprocess.run([binary, "sim", CLASSROOM, "--images", "--set", "duration=6", "--set", "sensors.images.width=480",
                    "--set", "sensors.images.height=240", "-q", "-o", data], check=True)
    done = subprocess.run([sys.executable, os.path.join(SOURCE, "examples", "python", "colour_detector.py"), data,
                           "--train", "10"], check=True, capture_output=True, text=True)
    assert "learned" in done.stdout
    ours = open(os.path.join(data, "detections.csv")).read().splitlines()
    theirs = open(os.path.join(data, "detections_simulated.csv")).read().splitlines()
    assert ours[0] == theirs[0] == "frame,class,u,v,w,h,score"
    assert len(ours) > 0.3 * len(theirs)  # a detector of its own: not the simulator's boxes, but boxes
    assert ours[1:] != theirs[1:]
    subprocess.run([binary, "run", CLASSROOM, "--dataset", data, "--set", "localization.feature_points=false", "-q",
                    "-o", run], check=True)
    m = json.load(open(os.path.join(run, "metrics.json")))
    assert m["frames"] == 91 and m["observations_per_frame"] > 1
