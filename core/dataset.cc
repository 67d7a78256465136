#include "core/dataset.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "core/csv.h"
#include "core/error.h"
#include "core/image_read.h"
#include "core/json_int.h"

namespace semloc {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr int kFormatVersion = 1;
const std::vector<std::string> kFramesHeader = {"frame", "t"};
const std::vector<std::string> kImuHeader = {"t", "gx", "gy", "gz", "ax", "ay", "az"};
const std::vector<std::string> kOdomHeader = {"t", "x", "y", "theta"};
const std::vector<std::string> kDetHeader = {"frame", "class", "u", "v", "w", "h", "score"};
const std::vector<std::string> kFeatHeader = {"frame", "id", "u", "v", "bx", "by", "bz"};
const std::vector<std::string> kEventsHeader = {"t", "type", "x", "y", "theta"};

std::string LaserHeader(int beams) {
  std::string h = "frame,t";
  for (int i = 0; i < beams; ++i) AppendF(&h, ",r%d", i);
  return h + "\n";
}

std::string Header(const std::vector<std::string>& cols) {
  std::string h;
  for (size_t i = 0; i < cols.size(); ++i) h += (i ? "," : "") + cols[i];
  return h + "\n";
}

json MetaToJson(const DatasetMeta& m) {
  json j;
  j["format"] = "semloc-dataset";
  j["version"] = kFormatVersion;
  j["scenario"] = m.scenario;
  j["seed"] = m.seed;
  j["duration_s"] = m.duration_s;
  j["camera"] = m.camera ? json{{"width", m.camera->width}, {"height", m.camera->height}} : json();
  if (m.images) j["images"] = json{{"width", m.images->width}, {"height", m.images->height}};
  j["laser"] = m.laser ? json{{"angle_min", m.laser->angle_min},
                              {"angle_increment", m.laser->angle_increment},
                              {"range_min", m.laser->range_min},
                              {"range_max", m.laser->range_max},
                              {"beams", m.laser->beams},
                              {"mount", {m.laser->mount_x, m.laser->mount_y, m.laser->mount_yaw}}}
                       : json();
  j["imu"] = m.imu;
  j["odometry"] = m.odometry;
  j["classes"] = m.classes;
  return j;
}

DatasetMeta MetaFromJson(const std::string& text, const std::string& path) {
  json j;
  try {
    j = json::parse(text);
    DatasetMeta m;
    if (j.at("format").get<std::string>() != "semloc-dataset") {
      throw InputError(path, 0, "key 'format': expected \"semloc-dataset\"");
    }
    if (JsonInt<int>(j, "version") != kFormatVersion) {
      throw InputError(path, 0, "key 'version': expected " + std::to_string(kFormatVersion));
    }
    m.scenario = j.at("scenario").get<std::string>();
    m.seed = JsonInt<uint64_t>(j, "seed");
    m.duration_s = j.at("duration_s").get<double>();
    if (!j.at("camera").is_null()) {
      m.camera = EquirectCamera{JsonInt<int>(j.at("camera"), "width"), JsonInt<int>(j.at("camera"), "height")};
      if (m.camera->width <= 0 || m.camera->height <= 0) {
        throw InputError(path, 0, "key 'camera': expected a positive width and height");
      }
    }
    if (j.contains("images") && !j["images"].is_null()) {
      m.images = EquirectCamera{JsonInt<int>(j.at("images"), "width"), JsonInt<int>(j.at("images"), "height")};
      if (m.images->width <= 0 || m.images->height <= 0 || !m.camera) {
        throw InputError(path, 0, "key 'images': expected a positive width and height, and a camera");
      }
    }
    if (!j.at("laser").is_null()) {
      const json& l = j["laser"];
      m.laser = LaserInfo{l.at("angle_min").get<double>(), l.at("angle_increment").get<double>(),
                          l.at("range_min").get<double>(), l.at("range_max").get<double>(),
                          JsonInt<int>(l, "beams")};
      if (m.laser->beams <= 0 || m.laser->beams > 100000) {
        throw InputError(path, 0, "key 'laser.beams': expected 1 to 100000, found " + std::to_string(m.laser->beams));
      }
      if (l.contains("mount")) {  // absent in datasets written before it: a laser at the robot's origin
        const auto mount = l["mount"].get<std::vector<double>>();
        if (mount.size() != 3 || !std::all_of(mount.begin(), mount.end(), [](double v) { return std::isfinite(v); })) {
          throw InputError(path, 0, "key 'laser.mount': expected [x, y, yaw], finite");
        }
        m.laser->mount_x = mount[0], m.laser->mount_y = mount[1], m.laser->mount_yaw = mount[2];
      }
    }
    m.imu = j.at("imu").get<bool>();
    m.odometry = j.at("odometry").get<bool>();
    m.classes = j.at("classes").get<std::vector<std::string>>();
    return m;
  } catch (const json::exception& e) {
    throw InputError(path, 0, std::string("bad meta.json: ") + e.what());
  }
}

double Quat(double yaw, bool z) { return z ? std::sin(yaw / 2) : std::cos(yaw / 2); }
}  // namespace

long GlitchCounts::Total() const {
  long n = 0;
  for (const auto& [k, v] : skipped) n += v;
  return n;
}

void AppendTumLine(std::string* out, double t, const Eigen::Vector3d& p, double yaw) {
  AppendF(out, "%.6f %.6f %.6f %.6f 0 0 %.9f %.9f\n", t, p.x(), p.y(), p.z(), Quat(yaw, true),
          Quat(yaw, false));
}

void AppendTumLine(std::string* out, double t, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (q.x() == 0 && q.y() == 0) {  // a rotation about z, written as the yaw form writes it
    AppendF(out, "%.6f %.6f %.6f %.6f 0 0 %.9f %.9f\n", t, p.x(), p.y(), p.z(), q.z(), q.w());
    return;
  }
  AppendF(out, "%.6f %.6f %.6f %.6f %.9f %.9f %.9f %.9f\n", t, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
}

std::string DatasetMetaToJson(const DatasetMeta& meta) { return MetaToJson(meta).dump(1) + "\n"; }

DatasetMeta DatasetMetaFromJson(const std::string& text, const std::string& path) { return MetaFromJson(text, path); }

std::string FloorPlanToJson(const FloorPlan& plan) {
  json walls = json::array(), objects = json::array();
  for (const Wall& w : plan.walls) {
    json pts = json::array();
    for (const auto& p : w.points) pts.push_back({p.x(), p.y()});
    walls.push_back({{"points", pts}, {"height", w.height_m}});
  }
  for (const MapObject& o : plan.objects) {
    objects.push_back({{"class", o.class_name}, {"x", o.x}, {"y", o.y}, {"z", o.z}, {"yaw", o.yaw},
                       {"size", {o.size.x(), o.size.y(), o.size.z()}}});
  }
  return json{{"walls", walls}, {"objects", objects}}.dump(1) + "\n";
}

FloorPlan FloorPlanFromJson(const std::string& text, const std::string& path) {
  try {
    const json j = json::parse(text);
    FloorPlan plan;
    for (const json& w : j.at("walls")) {
      Wall wall;
      wall.height_m = w.at("height").get<double>();
      for (const json& p : w.at("points")) wall.points.emplace_back(p.at(0).get<double>(), p.at(1).get<double>());
      plan.walls.push_back(std::move(wall));
    }
    for (const json& o : j.at("objects")) {
      MapObject obj;
      obj.class_name = o.at("class").get<std::string>();
      obj.x = o.at("x").get<double>();
      obj.y = o.at("y").get<double>();
      obj.z = o.at("z").get<double>();
      obj.yaw = o.at("yaw").get<double>();
      obj.size = {o.at("size").at(0).get<double>(), o.at("size").at(1).get<double>(),
                  o.at("size").at(2).get<double>()};
      plan.objects.push_back(std::move(obj));
    }
    return plan;
  } catch (const json::exception& e) {
    throw InputError(path, 0, std::string("bad map: ") + e.what());
  }
}

// ---------------------------------------------------------------- writer

DatasetWriter::DatasetWriter(DatasetMeta meta, FloorPlan map)
    : meta_(std::move(meta)), map_(std::move(map)) {
  frames_ = Header(kFramesHeader);
  imu_ = Header(kImuHeader);
  odom_ = Header(kOdomHeader);
  detections_ = Header(kDetHeader);
  features_ = Header(kFeatHeader);
  events_ = Header(kEventsHeader);
  if (meta_.laser) laser_ = LaserHeader(meta_.laser->beams);
}

void DatasetWriter::Add(const SensorFrame& f, const GroundTruthPose& truth, const Eigen::Quaterniond* orientation) {
  Add(f);
  if (orientation) {
    AppendTumLine(&truth_, truth.t, truth.position, *orientation);
  } else {
    AppendTumLine(&truth_, truth.t, truth.position, truth.yaw);
  }
}

void DatasetWriter::Add(const SensorFrame& f) {
  const long long k = f.index;
  AppendF(&frames_, "%lld,%.6f\n", k, f.t);
  for (const ImuSample& s : f.imu) {
    AppendF(&imu_, "%.6f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", s.t, s.gyro_rad_s.x(), s.gyro_rad_s.y(),
            s.gyro_rad_s.z(), s.accel_m_s2.x(), s.accel_m_s2.y(), s.accel_m_s2.z());
  }
  for (const OdomSample& o : f.odom) AppendF(&odom_, "%.6f,%.6f,%.6f,%.6f\n", o.t, o.x, o.y, o.theta);
  if (f.camera) {
    for (const Detection& d : f.camera->detections) {
      AppendF(&detections_, "%lld,%s,%.3f,%.3f,%.3f,%.3f,%.4f\n", k, d.class_name.c_str(), d.u, d.v,
              d.w, d.h, d.score);
    }
    for (const FeatureObservation& o : f.camera->features) {
      AppendF(&features_, "%lld,%lld,%.3f,%.3f,%.7f,%.7f,%.7f\n", k, static_cast<long long>(o.id),
              o.u, o.v, o.bearing.x(), o.bearing.y(), o.bearing.z());
    }
  }
  if (f.scan && meta_.laser) {
    AppendF(&laser_, "%lld,%.6f", k, f.scan->t);
    for (float r : f.scan->ranges) AppendF(&laser_, ",%.3f", r);
    laser_ += "\n";
  }
}

void DatasetWriter::AddEvent(const KidnapEvent& e) {
  AppendF(&events_, "%.6f,kidnap,%.6f,%.6f,%.6f\n", e.t, e.x, e.y, e.theta);
}

void DatasetWriter::Write(const std::string& dir) const {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw InputError(dir, 0, "cannot create output directory: " + ec.message());
  const fs::path d(dir);
  WriteFileAtomically(d / "meta.json", DatasetMetaToJson(meta_));
  WriteFileAtomically(d / "map.json", FloorPlanToJson(map_));
  WriteFileAtomically(d / "frames.csv", frames_);
  WriteFileAtomically(d / "groundtruth.tum", truth_);
  WriteFileAtomically(d / "events.csv", events_);
  if (meta_.imu) WriteFileAtomically(d / "imu.csv", imu_);
  if (meta_.odometry) WriteFileAtomically(d / "odometry.csv", odom_);
  if (meta_.camera) {
    WriteFileAtomically(d / "detections.csv", detections_);
    WriteFileAtomically(d / "features.csv", features_);
  }
  if (meta_.laser) WriteFileAtomically(d / "laser.csv", laser_);
}

// ---------------------------------------------------------------- reader

std::string DatasetImagePath(const std::string& dir, int64_t index) {
  char name[32];
  std::snprintf(name, sizeof name, "%06lld.png", static_cast<long long>(index));
  return (fs::path(dir) / "images" / name).string();
}

DatasetReader::DatasetReader(const std::string& dir, ReadOptions options) : dir_(dir), options_(options) {
  if (!IsDirectory(dir)) throw InputError(dir, 0, "not a dataset directory");
  const std::string meta_path = (fs::path(dir) / "meta.json").string();
  meta_ = MetaFromJson(ReadFile(meta_path), meta_path);
  const std::string map_path = (fs::path(dir) / "map.json").string();
  map_ = FloorPlanFromJson(ReadFile(map_path), map_path);
  ReadFrames(dir);
  if (meta_.imu) ReadImu(dir);
  if (meta_.odometry) ReadOdometry(dir);
  if (meta_.camera) {
    ReadDetections(dir);
    ReadFeatures(dir);
  }
  if (meta_.laser) ReadLaser(dir);
}

bool DatasetReader::Next(SensorFrame* frame) {
  if (next_ >= frames_.size()) return false;
  *frame = frames_[next_++];
  if (meta_.images && frame->camera) {
    // Loaded frame by frame: a recording's images do not all fit in memory.
    const std::string path = DatasetImagePath(dir_, frame->index);
    std::string said;
    cv::Mat image = ReadImage(path, cv::IMREAD_COLOR, &said);
    if (image.empty()) {
      if (options_.strict) throw InputError(path, 0, "missing or unreadable image" + (said.empty() ? "" : " (" + said + ")"));
      ++glitches_.skipped["images: missing or unreadable frame"];
    } else if (image.cols != meta_.images->width || image.rows != meta_.images->height) {
      throw InputError(path, 0, "expected a " + std::to_string(meta_.images->width) + "x" +
                                    std::to_string(meta_.images->height) + " image, found " +
                                    std::to_string(image.cols) + "x" + std::to_string(image.rows));
    } else {
      frame->camera->image = image;
    }
  }
  return true;
}

double DatasetReader::LatestSampleTime() const {
  // A sample this far after the recording's end is a damaged timestamp (1e300): skipped
  // and counted, so that it cannot make every later sample "not increase".
  return frames_.empty() ? INFINITY : frames_.back().t + 1.0;
}

size_t DatasetReader::FrameFor(double t) const {
  auto it = std::lower_bound(frames_.begin(), frames_.end(), t,
                             [](const SensorFrame& f, double v) { return f.t < v; });
  return it == frames_.end() ? frames_.size() - 1 : static_cast<size_t>(it - frames_.begin());
}

void DatasetReader::ReadFrames(const std::string& dir) {
  CsvReader csv((fs::path(dir) / "frames.csv").string(), kFramesHeader);
  while (csv.Next()) {
    csv.ExpectColumns(2);
    SensorFrame f;
    f.index = csv.Int(0);
    f.t = csv.Double(1);
    if (!std::isfinite(f.t)) csv.Fail("column 't': expected a finite time");
    if (f.index != static_cast<long long>(frames_.size())) {
      csv.Fail("column 'frame': expected " + std::to_string(frames_.size()));
    }
    if (!frames_.empty() && f.t <= frames_.back().t) csv.Fail("column 't': time does not increase");
    if (meta_.camera) {
      f.camera.emplace();
      f.camera->camera = *meta_.camera;
    }
    frames_.push_back(std::move(f));
  }
  if (frames_.empty()) csv.Fail("no frames");
}

namespace {
// Tracks the glitch policy for one stream: strict -> error, else skip and count.
class Glitches {
 public:
  Glitches(const CsvReader& csv, bool strict, GlitchCounts* counts)
      : csv_(csv), strict_(strict), counts_(counts) {}
  // Returns true when the row must be skipped.
  bool Check(bool ok, const std::string& what) {
    if (ok) return false;
    if (strict_) csv_.Fail(what);
    const std::string file = fs::path(csv_.path()).filename().string();
    ++counts_->skipped[file + ": " + what];
    return true;
  }

 private:
  const CsvReader& csv_;
  bool strict_;
  GlitchCounts* counts_;
};

// The row's frame number (column 0): a frame of frames.csv, never going backwards.
long long FrameColumn(const CsvReader& csv, size_t frames, long long* last_frame) {
  const long long k = csv.Int(0);
  if (k < 0 || k >= static_cast<long long>(frames)) {
    csv.Fail("column 'frame': " + std::to_string(k) + " is not a frame of frames.csv");
  }
  if (k < *last_frame) csv.Fail("column 'frame': frames go backwards");
  *last_frame = k;
  return k;
}

bool AllFinite(const CsvReader& csv, size_t from, size_t to) {
  for (size_t i = from; i < to; ++i)
    if (!std::isfinite(csv.Double(i))) return false;
  return true;
}
}  // namespace

void DatasetReader::ReadImu(const std::string& dir) {
  CsvReader csv((fs::path(dir) / "imu.csv").string(), kImuHeader);
  Glitches g(csv, options_.strict, &glitches_);
  double last_t = -INFINITY;
  while (csv.Next()) {
    csv.ExpectColumns(7);
    if (g.Check(AllFinite(csv, 0, 7), "non-finite value")) continue;
    ImuSample s;
    s.t = csv.Double(0);
    if (g.Check(s.t <= LatestSampleTime(), "time more than 1 s after the last frame")) continue;
    if (g.Check(s.t > last_t, "time does not increase")) continue;
    last_t = s.t;
    s.gyro_rad_s = {csv.Double(1), csv.Double(2), csv.Double(3)};
    s.accel_m_s2 = {csv.Double(4), csv.Double(5), csv.Double(6)};
    frames_[FrameFor(s.t)].imu.push_back(s);
  }
}

void DatasetReader::ReadOdometry(const std::string& dir) {
  CsvReader csv((fs::path(dir) / "odometry.csv").string(), kOdomHeader);
  Glitches g(csv, options_.strict, &glitches_);
  double last_t = -INFINITY;
  while (csv.Next()) {
    csv.ExpectColumns(4);
    if (g.Check(AllFinite(csv, 0, 4), "non-finite value")) continue;
    OdomSample o{csv.Double(0), csv.Double(1), csv.Double(2), csv.Double(3)};
    if (g.Check(o.t <= LatestSampleTime(), "time more than 1 s after the last frame")) continue;
    if (g.Check(o.t > last_t, "time does not increase")) continue;
    last_t = o.t;
    frames_[FrameFor(o.t)].odom.push_back(o);
  }
}

void DatasetReader::ReadDetections(const std::string& dir) {
  CsvReader csv((fs::path(dir) / "detections.csv").string(), kDetHeader);
  Glitches g(csv, options_.strict, &glitches_);
  const std::set<std::string> classes(meta_.classes.begin(), meta_.classes.end());
  long long last_frame = 0;
  while (csv.Next()) {
    csv.ExpectColumns(7);
    const long long k = FrameColumn(csv, frames_.size(), &last_frame);
    if (g.Check(AllFinite(csv, 2, 7), "non-finite value")) continue;
    if (g.Check(classes.count(csv.String(1)) > 0, "unknown class")) continue;
    Detection d{csv.String(1), csv.Double(2), csv.Double(3), csv.Double(4), csv.Double(5), csv.Double(6)};
    if (d.w <= 0 || d.h <= 0) csv.Fail("box size must be positive");
    frames_[k].camera->detections.push_back(std::move(d));
  }
}

void DatasetReader::ReadFeatures(const std::string& dir) {
  CsvReader csv((fs::path(dir) / "features.csv").string(), kFeatHeader);
  Glitches g(csv, options_.strict, &glitches_);
  long long last_frame = 0;
  while (csv.Next()) {
    csv.ExpectColumns(7);
    const long long k = FrameColumn(csv, frames_.size(), &last_frame);
    if (g.Check(AllFinite(csv, 2, 7), "non-finite value")) continue;
    FeatureObservation o;
    o.id = csv.Int(1);
    o.u = csv.Double(2);
    o.v = csv.Double(3);
    o.bearing = Eigen::Vector3d(csv.Double(4), csv.Double(5), csv.Double(6)).normalized();
    frames_[k].camera->features.push_back(o);
  }
}

void DatasetReader::ReadLaser(const std::string& dir) {
  const LaserInfo& info = *meta_.laser;
  std::vector<std::string> header = {"frame", "t"};
  for (int i = 0; i < info.beams; ++i) header.push_back(std::string("r").append(std::to_string(i)));
  CsvReader csv((fs::path(dir) / "laser.csv").string(), header);
  Glitches g(csv, options_.strict, &glitches_);
  double last_t = -INFINITY;
  long long last_frame = 0;
  while (csv.Next()) {
    csv.ExpectColumns(2 + info.beams);
    const long long k = FrameColumn(csv, frames_.size(), &last_frame);
    LaserScan scan;
    scan.t = csv.Double(1);
    if (!std::isfinite(scan.t)) csv.Fail("column 't': expected a finite time");
    if (g.Check(scan.t <= LatestSampleTime(), "time more than 1 s after the last frame")) continue;
    if (g.Check(scan.t > last_t, "time does not increase")) continue;
    last_t = scan.t;
    scan.angle_min = info.angle_min;
    scan.angle_increment = info.angle_increment;
    scan.range_min = info.range_min;
    scan.range_max = info.range_max;
    scan.mount_x = info.mount_x, scan.mount_y = info.mount_y, scan.mount_yaw = info.mount_yaw;
    scan.ranges.resize(info.beams);
    for (int i = 0; i < info.beams; ++i) {
      double r = csv.Double(2 + i);
      if (!std::isfinite(r)) {
        if (options_.strict) csv.Fail("column 'r" + std::to_string(i) + "': non-finite range");
        ++glitches_.skipped["laser.csv: non-finite range read as no return"];
        r = info.range_max;
      }
      scan.ranges[i] = static_cast<float>(r);
    }
    frames_[k].scan = std::move(scan);
  }
}

std::vector<GroundTruthPose> ReadTum(const std::string& path, std::vector<Eigen::Quaterniond>* orientations) {
  const std::string text = ReadFile(path);
  std::vector<GroundTruthPose> out;
  size_t pos = 0;
  int line = 0;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string row = text.substr(pos, end - pos);
    pos = end + 1;
    ++line;
    if (row.empty() || row[0] == '#') continue;
    double v[8];
    char tail = 0;
    if (std::sscanf(row.c_str(), "%lf %lf %lf %lf %lf %lf %lf %lf %c", &v[0], &v[1], &v[2], &v[3],
                    &v[4], &v[5], &v[6], &v[7], &tail) != 8) {
      throw InputError(path, line, "expected 8 numbers 't x y z qx qy qz qw'");
    }
    for (double x : v)
      if (!std::isfinite(x)) throw InputError(path, line, "non-finite value");
    GroundTruthPose p;
    p.t = v[0];
    p.position = {v[1], v[2], v[3]};
    // yaw of the quaternion (x, y, z, w) = (v4, v5, v6, v7)
    p.yaw = std::atan2(2 * (v[7] * v[6] + v[4] * v[5]), 1 - 2 * (v[5] * v[5] + v[6] * v[6]));
    if (!out.empty() && p.t < out.back().t) throw InputError(path, line, "time goes backwards");
    out.push_back(p);
    if (orientations) orientations->emplace_back(v[7], v[4], v[5], v[6]);  // (w, x, y, z)
  }
  return out;
}

std::vector<GroundTruthPose> ReadGroundTruth(const std::string& dir, std::vector<Eigen::Quaterniond>* orientations) {
  return ReadTum((fs::path(dir) / "groundtruth.tum").string(), orientations);
}

std::vector<KidnapEvent> ReadEvents(const std::string& dir) {
  CsvReader csv((fs::path(dir) / "events.csv").string(), kEventsHeader);
  std::vector<KidnapEvent> out;
  while (csv.Next()) {
    csv.ExpectColumns(5);
    if (csv.String(1) != "kidnap") csv.Fail("column 'type': expected 'kidnap'");
    out.push_back({csv.Double(0), csv.Double(2), csv.Double(3), csv.Double(4)});
  }
  return out;
}

}  // namespace semloc
