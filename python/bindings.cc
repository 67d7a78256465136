// semloc's Python module (import semloc; python/semloc/__init__.py wraps this _semloc):
// scenarios, the simulator's streams and datasets as numpy arrays, runs of the built-in
// methods or of a Python localizer scored by the same evaluator (bench/harness/run.h).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <map>
#include <string>
#include <vector>

#include "bench/harness/commands.h"
#include "bench/harness/run.h"
#include "core/dataset.h"
#include "core/error.h"
#include "sim/simulator.h"
#include "sim/world/scenario.h"

namespace py = pybind11;

namespace semloc::python {
namespace {

using Array = py::array_t<double>;

// A rows x cols array of doubles filled by fill(row, pointer to the row).
template <class F>
Array Rows(size_t rows, size_t cols, F fill) {
  Array a({rows, cols});
  auto m = a.mutable_unchecked<2>();
  for (size_t r = 0; r < rows; ++r) fill(r, &m(r, 0));
  return a;
}

Array Vector(const std::vector<double>& v) { return Array(static_cast<py::ssize_t>(v.size()), v.data()); }

// Streams gathered from a frame source, as numpy arrays.
struct Streams {
  std::vector<double> frame_t;
  std::vector<std::array<double, 7>> imu;    // t, gyro xyz, accel xyz
  std::vector<std::array<double, 4>> odom;   // t, x, y, theta
  std::vector<std::array<double, 7>> boxes;  // frame, class, u, v, w, h, score
  std::vector<std::string> classes;
  std::map<std::string, int> class_index;
  std::vector<double> scan_frame;
  std::vector<std::vector<float>> scans;

  void Add(const SensorFrame& f) {
    frame_t.push_back(f.t);
    for (const ImuSample& s : f.imu)
      imu.push_back({s.t, s.gyro_rad_s.x(), s.gyro_rad_s.y(), s.gyro_rad_s.z(), s.accel_m_s2.x(), s.accel_m_s2.y(),
                     s.accel_m_s2.z()});
    for (const OdomSample& o : f.odom) odom.push_back({o.t, o.x, o.y, o.theta});
    if (f.camera) {
      for (const Detection& d : f.camera->detections) {
        auto [it, added] = class_index.emplace(d.class_name, static_cast<int>(classes.size()));
        if (added) classes.push_back(d.class_name);
        boxes.push_back({static_cast<double>(f.index), static_cast<double>(it->second), d.u, d.v, d.w, d.h, d.score});
      }
    }
    if (f.scan) {
      scan_frame.push_back(static_cast<double>(f.index));
      scans.push_back(f.scan->ranges);
    }
  }

  py::dict ToDict() const {
    py::dict d;
    d["frame_t"] = Vector(frame_t);
    d["imu"] = Rows(imu.size(), 7, [&](size_t r, double* p) { std::copy(imu[r].begin(), imu[r].end(), p); });
    d["odometry"] = Rows(odom.size(), 4, [&](size_t r, double* p) { std::copy(odom[r].begin(), odom[r].end(), p); });
    d["detections"] = Rows(boxes.size(), 7, [&](size_t r, double* p) { std::copy(boxes[r].begin(), boxes[r].end(), p); });
    d["classes"] = classes;
    d["scan_frame"] = Vector(scan_frame);
    const size_t beams = scans.empty() ? 0 : scans.front().size();
    py::array_t<float> ranges({scans.size(), beams});
    auto m = ranges.mutable_unchecked<2>();
    for (size_t r = 0; r < scans.size(); ++r)
      for (size_t b = 0; b < beams && b < scans[r].size(); ++b) m(r, b) = scans[r][b];
    d["laser"] = ranges;
    return d;
  }
};

Array Truth(const std::vector<GroundTruthPose>& truth) {
  return Rows(truth.size(), 5, [&](size_t r, double* p) {
    const GroundTruthPose& g = truth[r];
    p[0] = g.t, p[1] = g.position.x(), p[2] = g.position.y(), p[3] = g.position.z(), p[4] = g.yaw;
  });
}

py::object Json(const nlohmann::json& j) { return py::module_::import("json").attr("loads")(j.dump()); }

// A Python object with process(frame) -> (x, y, theta[, localized]) as a Localizer.
class PythonLocalizer final : public Localizer {
 public:
  explicit PythonLocalizer(py::object method) : method_(std::move(method)) {}
  FrameEstimate Process(const SensorFrame& frame) override {
    ScopedStageTimer timer(&times_, "python");
    py::gil_scoped_acquire gil;
    // The frame is the harness's: valid during the call only (documented).
    const py::tuple r = method_.attr("process")(py::cast(&frame, py::return_value_policy::reference));
    if (r.size() != 3 && r.size() != 4) {
      throw InputError("<python>", 0, "process(frame) must return (x, y, theta) or (x, y, theta, localized)");
    }
    FrameEstimate e;
    e.t = frame.t;
    e.pose.x = r[0].cast<double>(), e.pose.y = r[1].cast<double>(), e.pose.theta = r[2].cast<double>();
    e.pose.localized = r.size() == 4 ? r[3].cast<bool>() : true;
    return e;
  }
  const StageTimes& times() const override { return times_; }

 private:
  py::object method_;
  StageTimes times_;
};

SensorStreams StreamsNamed(const std::vector<std::string>& names) {
  SensorStreams s{false, false, false, false, false, false};
  for (const std::string& n : names) {
    if (n == "detections") s.detections = true;
    else if (n == "features") s.features = true;
    else if (n == "images") s.images = true;
    else if (n == "imu") s.imu = true;
    else if (n == "odometry") s.odometry = true;
    else if (n == "laser") s.laser = true;
    else throw InputError("<python>", 0, "reads: unknown stream '" + n + "' (detections, features, images, imu, odometry, laser)");
  }
  return s;
}

py::dict Outcome(const harness::RunOutcome& o) {
  py::dict d;
  const size_t n = o.estimates.size();
  std::vector<double> t(n);
  for (size_t r = 0; r < n; ++r) t[r] = o.estimates[r].t;
  d["t"] = Vector(t);
  d["estimate"] = Rows(n, 3, [&](size_t r, double* p) {
    const PoseEstimate& e = o.estimates[r].pose;
    p[0] = e.x, p[1] = e.y, p[2] = e.theta;
  });
  d["truth"] = Truth(o.truth);
  d["position_error"] = Vector(o.eval.position_error);
  d["orientation_error"] = Vector(o.eval.orientation_error);
  py::array_t<bool> localized(static_cast<py::ssize_t>(n));
  for (size_t r = 0; r < n; ++r) localized.mutable_at(r) = o.estimates[r].pose.localized;
  d["localized"] = localized;
  py::dict stages;
  for (const std::string& s : o.times.Stages()) {
    const StageStats st = o.times.Stats(s);
    py::dict one;
    one["mean_ms"] = st.mean_ms, one["p50_ms"] = st.p50_ms, one["p95_ms"] = st.p95_ms, one["max_ms"] = st.max_ms;
    one["count"] = st.count;
    stages[py::str(s)] = one;
  }
  d["stages"] = stages;
  d["metrics"] = Json(o.metrics);
  return d;
}

}  // namespace
}  // namespace semloc::python

PYBIND11_MODULE(_semloc, m) {
  using namespace semloc;
  using namespace semloc::python;
  m.doc() = "semloc: simulation-and-benchmark harness for indoor localization (docs/python.md)";
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  py::class_<sim::Scenario>(m, "Scenario")
      .def_readonly("name", &sim::Scenario::name)
      .def_readonly("seed", &sim::Scenario::seed)
      .def_readonly("duration", &sim::Scenario::duration_s)
      .def_readonly("file", &sim::Scenario::file)
      .def_property_readonly("yaml", [](const sim::Scenario& s) { return s.as_run; })
      .def("__repr__", [](const sim::Scenario& s) { return "<semloc.Scenario " + s.name + " seed " + std::to_string(s.seed) + ">"; });
  m.def("load_scenario", &sim::LoadScenario, py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
        "A scenario file with --set style overrides ('key.path=value').");

  py::class_<SensorFrame>(m, "Frame", "One frame as a localizer sees it (valid during process() only).")
      .def_readonly("index", &SensorFrame::index)
      .def_readonly("t", &SensorFrame::t)
      .def_property_readonly("imu", [](const SensorFrame& f) {
        return Rows(f.imu.size(), 7, [&](size_t r, double* p) {
          const ImuSample& s = f.imu[r];
          p[0] = s.t, p[1] = s.gyro_rad_s.x(), p[2] = s.gyro_rad_s.y(), p[3] = s.gyro_rad_s.z();
          p[4] = s.accel_m_s2.x(), p[5] = s.accel_m_s2.y(), p[6] = s.accel_m_s2.z();
        });
      })
      .def_property_readonly("odometry", [](const SensorFrame& f) {
        return Rows(f.odom.size(), 4, [&](size_t r, double* p) {
          p[0] = f.odom[r].t, p[1] = f.odom[r].x, p[2] = f.odom[r].y, p[3] = f.odom[r].theta;
        });
      })
      .def_property_readonly("detections", [](const SensorFrame& f) {
        py::list boxes;
        if (f.camera)
          for (const Detection& d : f.camera->detections) boxes.append(py::make_tuple(d.class_name, d.u, d.v, d.w, d.h, d.score));
        return boxes;
      }, "(class, u, v, w, h, score) of each box: centre u, v and size in pixels")
      .def_property_readonly("image_width", [](const SensorFrame& f) { return f.camera ? f.camera->camera.width : 0; })
      .def_property_readonly("scan", [](const SensorFrame& f) -> py::object {
        if (!f.scan) return py::none();
        py::dict s;
        s["ranges"] = py::array_t<float>(static_cast<py::ssize_t>(f.scan->ranges.size()), f.scan->ranges.data());
        s["angle_min"] = f.scan->angle_min, s["angle_increment"] = f.scan->angle_increment;
        s["range_max"] = f.scan->range_max;
        return std::move(s);
      });

  m.def("simulate", [](const sim::Scenario& scenario) {
    Streams streams;
    std::vector<GroundTruthPose> truth;
    {
      py::gil_scoped_release release;
      sim::Simulator simulator(scenario);
      SensorFrame frame;
      while (simulator.Next(&frame)) {
        streams.Add(frame);
        truth.push_back(simulator.truth());
      }
    }
    py::dict d = streams.ToDict();
    d["truth"] = Truth(truth);
    return d;
  }, py::arg("scenario"), "Every stream of the scenario's simulation as numpy arrays (docs/python.md).");

  m.def("read_dataset", [](const std::string& dir) {
    Streams streams;
    std::vector<GroundTruthPose> truth;
    {
      py::gil_scoped_release release;
      DatasetReader reader(dir);
      SensorFrame frame;
      while (reader.Next(&frame)) streams.Add(frame);
      truth = ReadGroundTruth(dir);
    }
    py::dict d = streams.ToDict();
    d["truth"] = Truth(truth);
    return d;
  }, py::arg("dir"), "A dataset's streams (CSV or sensors.bin) as numpy arrays.");

  m.def("write_dataset", [](const std::string& scenario, const std::string& dir, const std::vector<std::string>& overrides,
                            const std::string& format, bool images) {
    harness::SimArgs a;
    a.scenario = scenario, a.output_dir = dir, a.overrides = overrides, a.images = images, a.quiet = true;
    a.format = StorageFromName(format);
    py::gil_scoped_release release;
    return harness::RunSimCommand(a);
  }, py::arg("scenario"), py::arg("dir"), py::arg("overrides") = std::vector<std::string>{}, py::arg("format") = "csv",
     py::arg("images") = false, "semloc sim: the scenario simulated into a dataset directory (format 'csv' or 'binary').");

  m.def("run", [](const sim::Scenario& scenario, const std::string& dataset, py::object localizer,
                  const std::vector<std::string>& reads, const std::string& name) {
    std::unique_ptr<PythonLocalizer> python;
    harness::ExternalMethod method;
    if (!localizer.is_none()) {
      python = std::make_unique<PythonLocalizer>(localizer);
      method.localizer = python.get();
      method.traits.consumed = StreamsNamed(reads);
      method.traits.features = "python";
      method.traits.description = "Python localizer " + name;
      method.traits.why_no_bound = "a Python localizer's noise model is its own: no bound is computed for it";
      method.name = name;
    }
    harness::RunOutcome outcome;
    {
      py::gil_scoped_release release;
      outcome = harness::RunScenario(scenario, dataset, python ? &method : nullptr);
    }
    return Outcome(outcome);
  }, py::arg("scenario"), py::arg("dataset") = "", py::arg("localizer") = py::none(),
     py::arg("reads") = std::vector<std::string>{}, py::arg("name") = "python",
     "A run of the scenario's method, or of localizer (an object with process(frame)), scored by semloc's evaluator.");
}
