#include "core/dataset.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "core/angles.h"
#include "core/columnar.h"
#include "core/csv.h"
#include "core/output_files.h"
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
  if (m.storage != DatasetMeta::Storage::kCsv) j["storage"] = StorageName(m.storage);  // absent: CSV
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
    if (j.contains("storage")) {
      const std::string storage = j["storage"].get<std::string>();
      if (storage != "csv" && storage != "binary") {
        throw InputError(path, 0, "key 'storage': expected \"csv\" or \"binary\", found \"" + storage + "\"");
      }
      m.storage = StorageFromName(storage);
    }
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

// ---------------------------------------------------------------- storage

const char* StorageName(DatasetMeta::Storage storage) {
  return storage == DatasetMeta::Storage::kBinary ? "binary" : "csv";
}

DatasetMeta::Storage StorageFromName(const std::string& name) {
  if (name == "csv") return DatasetMeta::Storage::kCsv;
  if (name == "binary") return DatasetMeta::Storage::kBinary;
  throw std::invalid_argument("expected csv or binary, found '" + name + "'");
}

namespace {
constexpr const char* kBinaryFile = "sensors.bin";
enum BinaryStream { kFrames, kImu, kOdom, kDetections, kFeatures, kLaser };

// sensors.bin's streams: the CSV files' columns, each typed as its CSV text is printed
// (DatasetWriter::Add), so that a value reads back as the same double from either.
std::vector<StreamSpec> BinaryStreams(int beams) {
  const ColumnType integer{ColumnType::kInt, 0}, text{ColumnType::kString, 0};
  auto fixed = [](int digits) { return ColumnType{ColumnType::kFixed, digits}; };
  const ColumnType significant{ColumnType::kSignificant, 9};
  std::vector<ColumnSpec> laser = {{"frame", integer}, {"t", fixed(6)}};
  for (int i = 0; i < beams; ++i) laser.push_back({std::string("r").append(std::to_string(i)), fixed(3)});
  return {
      {"frames", {{"frame", integer}, {"t", fixed(6)}}},
      {"imu", {{"t", fixed(6)}, {"gx", significant}, {"gy", significant}, {"gz", significant},
               {"ax", significant}, {"ay", significant}, {"az", significant}}},
      {"odometry", {{"t", fixed(6)}, {"x", fixed(6)}, {"y", fixed(6)}, {"theta", fixed(6)}}},
      {"detections", {{"frame", integer}, {"class", text}, {"u", fixed(3)}, {"v", fixed(3)}, {"w", fixed(3)},
                      {"h", fixed(3)}, {"score", fixed(4)}}},
      // A bearing is stored as its difference from the direction of its pixel (in units of
      // 1e-7, see DatasetPixelDirections), flagged per component; where that does not apply, as its
      // value in b*.
      {"features", {{"frame", integer}, {"id", integer}, {"u", fixed(3)}, {"v", fixed(3)}, {"predicted", integer},
                    {"dbx", integer}, {"dby", integer}, {"dbz", integer}, {"bx", fixed(7)}, {"by", fixed(7)},
                    {"bz", fixed(7)}}},
      {"laser", laser},
  };
}
}  // namespace

// A feature's bearing is the direction of its pixel (the simulator makes it so), to the
// pixel's rounding: predicted from the stored pixel, the bearing's digits cost about one
// byte instead of four. The writer and the reader predict with the dataset's camera
// (meta.json), the same way.
//
// The direction comes from tables of the azimuth's and the elevation's cosine and sine at
// whole pixels (libm, once per camera) and the angle-addition formulas over the pixel's
// fraction, whose angle is below 2 pi / W: its cosine and sine to the fifth power are
// exact to about 1e-12 at W = 1920, at a few multiplications instead of two sincos per
// feature. A camera over 65 536 pixels a side takes DirectionFromPixel instead.
struct DatasetPixelDirections {
  explicit DatasetPixelDirections(const EquirectCamera& c) : camera(c) {
    tables = c.width <= 65536 && c.height <= 65536;
    if (!tables) return;
    for (int i = 0; i <= c.width; ++i) {
      const double a = c.BearingFromU(i);
      cos_a.push_back(std::cos(a)), sin_a.push_back(std::sin(a));
    }
    for (int j = 0; j <= c.height; ++j) {
      const double e = c.ElevationFromV(j);
      cos_e.push_back(std::cos(e)), sin_e.push_back(std::sin(e));
    }
  }
  // p[k]: the direction's component k in units of 1e-7, rounded; bit k of the result is
  // set where that rounding is decided by a margin (1e-3 of a unit) no libm or compiler
  // difference between the writing and the reading machine comes near.
  int operator()(double u, double v, int64_t p[3]) const {
    Eigen::Vector3d d;
    if (!tables) {
      if (!std::isfinite(u) || !std::isfinite(v)) return 0;
      d = camera.DirectionFromPixel(u, v);
    } else {
      if (!(u >= 0 && u <= camera.width && v >= 0 && v <= camera.height)) return 0;  // NaN too
      const int i = static_cast<int>(u), j = static_cast<int>(v);
      double ca, sa, ce, se;
      Rotated(cos_a[i], sin_a[i], (u - i) * rad_per_u, &ca, &sa);
      Rotated(cos_e[j], sin_e[j], (v - j) * rad_per_v, &ce, &se);
      d = {ce * ca, ce * sa, se};
    }
    int ok = 0;
    for (int k = 0; k < 3; ++k) {
      const double scaled = d[k] * 1e7;  // |scaled| <= 1e7 + rounding
      p[k] = static_cast<int64_t>(scaled + (scaled < 0 ? -0.5 : 0.5));  // half away from zero
      if (std::fabs(scaled - static_cast<double>(p[k])) < 0.5 - 1e-3) ok |= 1 << k;
    }
    return ok;
  }
  // (cos, sin) of angle + x from those of angle, for |x| < 0.1 (Taylor series to x^6 and
  // x^5; multiplications by constants, not divisions).
  static void Rotated(double c, double s, double x, double* c_out, double* s_out) {
    const double x2 = x * x;
    const double cx = 1 - x2 * 0.5 * (1 - x2 * (1.0 / 12) * (1 - x2 * (1.0 / 30)));
    const double sx = x * (1 - x2 * (1.0 / 6) * (1 - x2 * 0.05));
    *c_out = c * cx - s * sx;
    *s_out = s * cx + c * sx;
  }

  EquirectCamera camera;
  bool tables = false;
  std::vector<double> cos_a, sin_a, cos_e, sin_e;
  double rad_per_u = -kTwoPi / camera.width, rad_per_v = -kPi / camera.height;  // d angle / d pixel
};

// ---------------------------------------------------------------- writer

DatasetWriter::DatasetWriter(DatasetMeta meta, FloorPlan map, std::string dir)
    : meta_(std::move(meta)), map_(std::move(map)), dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw InputError(dir_, 0, "cannot create output directory: " + ec.message());
  if (meta_.storage == DatasetMeta::Storage::kBinary) {
    binary_ = std::make_unique<ColumnarWriter>((fs::path(dir_) / kBinaryFile).string(),
                                               BinaryStreams(meta_.laser ? meta_.laser->beams : 0));
    if (meta_.camera) directions_ = std::make_unique<DatasetPixelDirections>(*meta_.camera);
  } else {
    frames_ = Header(kFramesHeader);
    imu_ = Header(kImuHeader);
    odom_ = Header(kOdomHeader);
    detections_ = Header(kDetHeader);
    features_ = Header(kFeatHeader);
    if (meta_.laser) laser_ = LaserHeader(meta_.laser->beams);
  }
  events_ = Header(kEventsHeader);
}

DatasetWriter::~DatasetWriter() = default;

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
  if (binary_) {
    ColumnarWriter& b = *binary_;
    b.Int(kFrames, k), b.Double(kFrames, f.t), b.EndRow(kFrames);
    for (const ImuSample& s : f.imu) {
      b.Double(kImu, s.t);
      for (int i = 0; i < 3; ++i) b.Double(kImu, s.gyro_rad_s[i]);
      for (int i = 0; i < 3; ++i) b.Double(kImu, s.accel_m_s2[i]);
      b.EndRow(kImu);
    }
    for (const OdomSample& o : f.odom) {
      b.Double(kOdom, o.t), b.Double(kOdom, o.x), b.Double(kOdom, o.y), b.Double(kOdom, o.theta), b.EndRow(kOdom);
    }
    if (f.camera) {
      for (const Detection& d : f.camera->detections) {
        b.Int(kDetections, k), b.String(kDetections, d.class_name);
        for (double v : {d.u, d.v, d.w, d.h, d.score}) b.Double(kDetections, v);
        b.EndRow(kDetections);
      }
      for (const FeatureObservation& o : f.camera->features) {
        b.Int(kFeatures, k), b.Int(kFeatures, static_cast<long long>(o.id));
        // The pixel as it reads back, and the bearing's digits against its direction.
        int64_t nu = 0, nv = 0, p[3], digits[3] = {0, 0, 0};
        int predicted = 0;
        const bool pixel = directions_ && FixedDigits(o.u, 3, &nu) && FixedDigits(o.v, 3, &nv);
        if (pixel) {
          b.Digits(kFeatures, nu), b.Digits(kFeatures, nv);
        } else {
          b.Double(kFeatures, o.u), b.Double(kFeatures, o.v);
        }
        if (pixel) {
          const int ok = (*directions_)(static_cast<double>(nu) / 1e3, static_cast<double>(nv) / 1e3, p);
          for (int c = 0; c < 3; ++c)
            if ((ok >> c & 1) && FixedDigits(o.bearing[c], 7, &digits[c])) predicted |= 1 << c;
        }
        b.Int(kFeatures, predicted);
        for (int c = 0; c < 3; ++c) b.Int(kFeatures, predicted >> c & 1 ? digits[c] - p[c] : 0);
        for (int c = 0; c < 3; ++c) {
          if (predicted >> c & 1) b.Digits(kFeatures, 0);
          else b.Double(kFeatures, o.bearing[c]);
        }
        b.EndRow(kFeatures);
      }
    }
    if (f.scan && meta_.laser) {
      if (static_cast<int>(f.scan->ranges.size()) != meta_.laser->beams) {
        throw std::logic_error("DatasetWriter: a scan of " + std::to_string(f.scan->ranges.size()) +
                               " beams, the dataset's have " + std::to_string(meta_.laser->beams));
      }
      b.Int(kLaser, k), b.Double(kLaser, f.scan->t);
      for (float r : f.scan->ranges) b.Double(kLaser, r);
      b.EndRow(kLaser);
    }
    return;
  }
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

void DatasetWriter::Finish() {
  const fs::path d(dir_);
  if (binary_) binary_->Finish();
  WriteFileAtomically(d / "meta.json", DatasetMetaToJson(meta_));
  WriteFileAtomically(d / "map.json", FloorPlanToJson(map_));
  WriteFileAtomically(d / "groundtruth.tum", truth_);
  WriteFileAtomically(d / "events.csv", events_);
  if (binary_) return;
  WriteFileAtomically(d / "frames.csv", frames_);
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

namespace {
// One stream's rows, from its CSV file or from a stream of sensors.bin: the reader's
// checks below see the same fields either way.
class Rows {
 public:
  virtual ~Rows() = default;
  virtual bool Next() = 0;
  virtual void ExpectColumns(size_t n) const = 0;
  virtual double Double(size_t column) const = 0;
  virtual long long Int(size_t column) const = 0;
  virtual const std::string& String(size_t column) const = 0;
  // The stream's name in glitch counts: "imu.csv", "imu (sensors.bin)".
  virtual const std::string& name() const = 0;
  [[noreturn]] virtual void Fail(const std::string& what) const = 0;
};

class CsvRows : public Rows {
 public:
  CsvRows(const std::string& path, const std::vector<std::string>& header)
      : csv_(path, header), name_(fs::path(path).filename().string()) {}
  bool Next() override { return csv_.Next(); }
  void ExpectColumns(size_t n) const override { csv_.ExpectColumns(n); }
  double Double(size_t c) const override { return csv_.Double(c); }
  long long Int(size_t c) const override { return csv_.Int(c); }
  const std::string& String(size_t c) const override { return csv_.String(c); }
  const std::string& name() const override { return name_; }
  [[noreturn]] void Fail(const std::string& what) const override { csv_.Fail(what); }

 private:
  CsvReader csv_;
  std::string name_;
};

class BinaryRows : public Rows {
 public:
  BinaryRows(const ColumnarReader& file, const StreamSpec& expected)
      : path_(file.path()), stream_(expected.name), name_(expected.name + " (" + kBinaryFile + ")"),
        cursor_(Open(file, expected)) {}
  bool Next() override { return cursor_.Next(); }
  void ExpectColumns(size_t) const override {}  // the stream's columns were checked when it was opened
  double Double(size_t c) const override { return cursor_.Double(c); }
  long long Int(size_t c) const override { return cursor_.Int(c); }
  const std::string& String(size_t c) const override { return cursor_.String(c); }
  const std::string& name() const override { return name_; }
  [[noreturn]] void Fail(const std::string& what) const override {
    throw InputError(path_, 0, stream_ + " row " + std::to_string(cursor_.row()) + ": " + what);
  }

 private:
  static ColumnarReader::Cursor Open(const ColumnarReader& file, const StreamSpec& expected) {
    const int s = file.Find(expected.name);
    if (s < 0) throw InputError(file.path(), 0, "no stream '" + expected.name + "'");
    const StreamSpec& found = file.streams()[s];
    bool same = found.columns.size() == expected.columns.size();
    for (size_t c = 0; same && c < found.columns.size(); ++c) {
      same = found.columns[c].name == expected.columns[c].name &&
             found.columns[c].type.kind == expected.columns[c].type.kind &&
             found.columns[c].type.digits == expected.columns[c].type.digits;
    }
    if (!same) {
      throw InputError(file.path(), 0, "stream '" + expected.name + "' has " + std::to_string(found.columns.size()) +
                                           " columns, not the " + std::to_string(expected.columns.size()) +
                                           " meta.json's dataset has, with their types");
    }
    return file.Open(s);
  }
  std::string path_, stream_, name_;
  ColumnarReader::Cursor cursor_;
};

// sensors.bin's features as the CSV file's columns: each bearing component from the
// direction of the pixel plus its stored difference, or from its own column.
class FeatureRows : public Rows {
 public:
  FeatureRows(std::unique_ptr<Rows> stored, const EquirectCamera& camera)
      : stored_(std::move(stored)), directions_(camera) {}
  bool Next() override {
    if (!stored_->Next()) return false;
    values_[2] = stored_->Double(2), values_[3] = stored_->Double(3);
    const long long predicted = stored_->Int(4);
    if (predicted < 0 || predicted > 7) Fail("column 'predicted': expected 0 to 7");
    int64_t p[3];
    const int ok = directions_(values_[2], values_[3], p);
    if ((predicted & ok) != predicted) Fail("a bearing is marked predicted where its pixel does not predict it");
    for (int c = 0; c < 3; ++c) {
      if (!(predicted >> c & 1)) {
        values_[4 + c] = stored_->Double(8 + c);
        continue;
      }
      // A writer's difference is below 2^53 (FixedDigits' bound plus the direction's).
      const long long d = stored_->Int(5 + c);
      if (d <= -(1LL << 53) || d >= (1LL << 53)) Fail("column 'db" + std::string(1, "xyz"[c]) + "': out of range");
      values_[4 + c] = static_cast<double>(p[c] + d) / 1e7;
    }
    return true;
  }
  void ExpectColumns(size_t) const override {}
  double Double(size_t c) const override { return values_.at(c); }
  long long Int(size_t c) const override { return stored_->Int(c); }  // frame, id
  const std::string& String(size_t c) const override { return stored_->String(c); }
  const std::string& name() const override { return stored_->name(); }
  [[noreturn]] void Fail(const std::string& what) const override {
    stored_->Fail(what);
    std::terminate();  // not reached: Fail throws (a virtual call GCC cannot see is noreturn)
  }

 private:
  std::unique_ptr<Rows> stored_;
  DatasetPixelDirections directions_;
  std::array<double, 7> values_{};
};

// Tracks the glitch policy for one stream: strict -> error, else skip and count.
class Glitches {
 public:
  Glitches(const Rows& rows, bool strict, GlitchCounts* counts) : rows_(rows), strict_(strict), counts_(counts) {}
  // Returns true when the row must be skipped.
  bool Check(bool ok, const std::string& what) {
    if (ok) return false;
    if (strict_) rows_.Fail(what);
    ++counts_->skipped[rows_.name() + ": " + what];
    return true;
  }

 private:
  const Rows& rows_;
  bool strict_;
  GlitchCounts* counts_;
};

// Columns from, from + 1, ... of the row, read once (a number that is not one is an error
// there, in column order).
template <size_t N>
std::array<double, N> Values(const Rows& rows, size_t from) {
  std::array<double, N> v;
  for (size_t i = 0; i < N; ++i) v[i] = rows.Double(from + i);
  return v;
}

template <size_t N>
bool AllFinite(const std::array<double, N>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

std::vector<std::string> LaserColumns(int beams) {
  std::vector<std::string> header = {"frame", "t"};
  for (int i = 0; i < beams; ++i) header.push_back(std::string("r").append(std::to_string(i)));
  return header;
}
}  // namespace

// One sensor stream, read a sample ahead of the frames: Fill(frame) adds every sample
// that belongs to that frame. The frame a sample belongs to never decreases along a
// stream (times increase; frame columns do not go backwards), so one pass suffices.
class DatasetReader::Stream {
 public:
  Stream(std::unique_ptr<Rows> rows, const std::vector<double>& frame_times, bool strict, GlitchCounts* counts)
      : rows_(std::move(rows)), frame_times_(frame_times), glitches_(*rows_, strict, counts), strict_(strict),
        counts_(counts) {}
  virtual ~Stream() = default;
  void Fill(SensorFrame* frame) {
    if (!started_) started_ = true, more_ = Read();
    while (more_ && frame_ == static_cast<size_t>(frame->index)) {
      Attach(frame);
      more_ = Read();
    }
  }

 protected:
  // The next accepted sample (into the subclass) and its frame (frame_); false at the end.
  virtual bool Read() = 0;
  virtual void Attach(SensorFrame* frame) = 0;

  // The frame that receives a sample at time t: the first with t_frame >= t (the last
  // frame for a later one).
  size_t FrameFor(double t) const {
    const auto it = std::lower_bound(frame_times_.begin(), frame_times_.end(), t);
    return it == frame_times_.end() ? frame_times_.size() - 1 : static_cast<size_t>(it - frame_times_.begin());
  }
  // A sample this far after the recording's end is a damaged timestamp (1e300): skipped
  // and counted, so that it cannot make every later sample "not increase".
  double LatestSampleTime() const { return frame_times_.back() + 1.0; }
  // The row's frame number (column 0): a frame of frames.csv, never going backwards.
  size_t FrameColumn() {
    const long long k = rows_->Int(0);
    if (k < 0 || k >= static_cast<long long>(frame_times_.size())) {
      rows_->Fail("column 'frame': " + std::to_string(k) + " is not a frame of frames.csv");
    }
    if (k < last_frame_) rows_->Fail("column 'frame': frames go backwards");
    last_frame_ = k;
    return static_cast<size_t>(k);
  }
  // A timed sample: skipped when non-finite, far after the end or not after the last.
  bool Timed(double t) {
    if (glitches_.Check(t <= LatestSampleTime(), "time more than 1 s after the last frame")) return false;
    if (glitches_.Check(t > last_t_, "time does not increase")) return false;
    last_t_ = t;
    return true;
  }

  std::unique_ptr<Rows> rows_;
  const std::vector<double>& frame_times_;
  Glitches glitches_;
  bool strict_;
  GlitchCounts* counts_;
  size_t frame_ = 0;

 private:
  bool started_ = false, more_ = false;
  long long last_frame_ = 0;
  double last_t_ = -INFINITY;
};

namespace {
class ImuStream : public DatasetReader::Stream {
 public:
  using Stream::Stream;

 private:
  bool Read() override {
    while (rows_->Next()) {
      rows_->ExpectColumns(7);
      const auto v = Values<7>(*rows_, 0);
      if (glitches_.Check(AllFinite(v), "non-finite value")) continue;
      const double t = v[0];
      if (!Timed(t)) continue;
      sample_.t = t;
      sample_.gyro_rad_s = {v[1], v[2], v[3]};
      sample_.accel_m_s2 = {v[4], v[5], v[6]};
      frame_ = FrameFor(t);
      return true;
    }
    return false;
  }
  void Attach(SensorFrame* f) override { f->imu.push_back(sample_); }
  ImuSample sample_;
};

class OdometryStream : public DatasetReader::Stream {
 public:
  using Stream::Stream;

 private:
  bool Read() override {
    while (rows_->Next()) {
      rows_->ExpectColumns(4);
      const auto v = Values<4>(*rows_, 0);
      if (glitches_.Check(AllFinite(v), "non-finite value")) continue;
      sample_ = {v[0], v[1], v[2], v[3]};
      if (!Timed(sample_.t)) continue;
      frame_ = FrameFor(sample_.t);
      return true;
    }
    return false;
  }
  void Attach(SensorFrame* f) override { f->odom.push_back(sample_); }
  OdomSample sample_;
};

class DetectionStream : public DatasetReader::Stream {
 public:
  DetectionStream(std::unique_ptr<Rows> rows, const std::vector<double>& times, bool strict, GlitchCounts* counts,
                  const std::vector<std::string>& classes)
      : Stream(std::move(rows), times, strict, counts), classes_(classes.begin(), classes.end()) {}

 private:
  bool Read() override {
    while (rows_->Next()) {
      rows_->ExpectColumns(7);
      frame_ = FrameColumn();
      const auto v = Values<5>(*rows_, 2);
      if (glitches_.Check(AllFinite(v), "non-finite value")) continue;
      if (glitches_.Check(classes_.count(rows_->String(1)) > 0, "unknown class")) continue;
      sample_ = {rows_->String(1), v[0], v[1], v[2], v[3], v[4]};
      if (sample_.w <= 0 || sample_.h <= 0) rows_->Fail("box size must be positive");
      return true;
    }
    return false;
  }
  void Attach(SensorFrame* f) override { f->camera->detections.push_back(sample_); }
  std::set<std::string> classes_;
  Detection sample_;
};

class FeatureStream : public DatasetReader::Stream {
 public:
  using Stream::Stream;

 private:
  bool Read() override {
    while (rows_->Next()) {
      rows_->ExpectColumns(7);
      frame_ = FrameColumn();
      const auto v = Values<5>(*rows_, 2);
      if (glitches_.Check(AllFinite(v), "non-finite value")) continue;
      sample_.id = rows_->Int(1);
      sample_.u = v[0];
      sample_.v = v[1];
      sample_.bearing = Eigen::Vector3d(v[2], v[3], v[4]).normalized();
      return true;
    }
    return false;
  }
  void Attach(SensorFrame* f) override { f->camera->features.push_back(sample_); }
  FeatureObservation sample_;
};

class LaserStream : public DatasetReader::Stream {
 public:
  LaserStream(std::unique_ptr<Rows> rows, const std::vector<double>& times, bool strict, GlitchCounts* counts,
              const LaserInfo& info)
      : Stream(std::move(rows), times, strict, counts), info_(info) {}

 private:
  bool Read() override {
    while (rows_->Next()) {
      rows_->ExpectColumns(2 + info_.beams);
      frame_ = FrameColumn();
      LaserScan& scan = sample_;
      scan.t = rows_->Double(1);
      if (!std::isfinite(scan.t)) rows_->Fail("column 't': expected a finite time");
      if (!Timed(scan.t)) continue;
      scan.angle_min = info_.angle_min;
      scan.angle_increment = info_.angle_increment;
      scan.range_min = info_.range_min;
      scan.range_max = info_.range_max;
      scan.mount_x = info_.mount_x, scan.mount_y = info_.mount_y, scan.mount_yaw = info_.mount_yaw;
      scan.ranges.resize(info_.beams);
      for (int i = 0; i < info_.beams; ++i) {
        double r = rows_->Double(2 + i);
        if (!std::isfinite(r)) {
          if (strict_) rows_->Fail("column 'r" + std::to_string(i) + "': non-finite range");
          ++counts_->skipped[rows_->name() + ": non-finite range read as no return"];
          r = info_.range_max;
        }
        scan.ranges[i] = static_cast<float>(r);
      }
      return true;
    }
    return false;
  }
  void Attach(SensorFrame* f) override { f->scan = sample_; }
  LaserInfo info_;
  LaserScan sample_;
};
}  // namespace

DatasetReader::DatasetReader(const std::string& dir, ReadOptions options) : dir_(dir), options_(options) {
  if (!IsDirectory(dir)) throw InputError(dir, 0, "not a dataset directory");
  const std::string meta_path = (fs::path(dir) / "meta.json").string();
  meta_ = MetaFromJson(ReadFile(meta_path), meta_path);
  const std::string map_path = (fs::path(dir) / "map.json").string();
  map_ = FloorPlanFromJson(ReadFile(map_path), map_path);
  // The rows of one stream, from its CSV file or from sensors.bin.
  std::vector<StreamSpec> specs;
  if (meta_.storage == DatasetMeta::Storage::kBinary) {
    binary_ = std::make_unique<ColumnarReader>((fs::path(dir) / kBinaryFile).string());
    specs = BinaryStreams(meta_.laser ? meta_.laser->beams : 0);
  }
  auto rows = [&](BinaryStream s, const char* csv, const std::vector<std::string>& header) -> std::unique_ptr<Rows> {
    if (binary_) return std::make_unique<BinaryRows>(*binary_, specs[s]);
    return std::make_unique<CsvRows>((fs::path(dir) / csv).string(), header);
  };
  {
    const std::unique_ptr<Rows> frames = rows(kFrames, "frames.csv", kFramesHeader);
    while (frames->Next()) {
      frames->ExpectColumns(2);
      const long long index = frames->Int(0);
      const double t = frames->Double(1);
      if (!std::isfinite(t)) frames->Fail("column 't': expected a finite time");
      if (index != static_cast<long long>(frame_times_.size())) {
        frames->Fail("column 'frame': expected " + std::to_string(frame_times_.size()));
      }
      if (!frame_times_.empty() && t <= frame_times_.back()) frames->Fail("column 't': time does not increase");
      frame_times_.push_back(t);
    }
    if (frame_times_.empty()) frames->Fail("no frames");
  }
  const bool strict = options_.strict;
  const SensorStreams& read = options_.streams;
  if (meta_.imu && read.imu) {
    streams_.push_back(std::make_unique<ImuStream>(rows(kImu, "imu.csv", kImuHeader), frame_times_, strict, &glitches_));
  }
  if (meta_.odometry && read.odometry) {
    streams_.push_back(
        std::make_unique<OdometryStream>(rows(kOdom, "odometry.csv", kOdomHeader), frame_times_, strict, &glitches_));
  }
  if (meta_.camera && read.detections) {
    streams_.push_back(std::make_unique<DetectionStream>(rows(kDetections, "detections.csv", kDetHeader), frame_times_,
                                                         strict, &glitches_, meta_.classes));
  }
  if (meta_.camera && read.features) {
    std::unique_ptr<Rows> features = rows(kFeatures, "features.csv", kFeatHeader);
    if (binary_) features = std::make_unique<FeatureRows>(std::move(features), *meta_.camera);
    streams_.push_back(std::make_unique<FeatureStream>(std::move(features), frame_times_, strict, &glitches_));
  }
  if (meta_.laser && read.laser) {
    streams_.push_back(std::make_unique<LaserStream>(rows(kLaser, "laser.csv", LaserColumns(meta_.laser->beams)),
                                                     frame_times_, strict, &glitches_, *meta_.laser));
  }
}

DatasetReader::~DatasetReader() = default;

bool DatasetReader::Next(SensorFrame* frame) {
  if (next_ >= frame_times_.size()) return false;
  // The caller's frame is refilled in place: its vectors keep their capacity.
  frame->index = static_cast<int64_t>(next_);
  frame->t = frame_times_[next_++];
  frame->imu.clear();
  frame->odom.clear();
  frame->scan.reset();
  if (meta_.camera) {
    if (!frame->camera) frame->camera.emplace();
    frame->camera->camera = *meta_.camera;
    frame->camera->detections.clear();
    frame->camera->features.clear();
    frame->camera->image = cv::Mat();
  } else {
    frame->camera.reset();
  }
  for (const auto& s : streams_) s->Fill(frame);
  if (meta_.images && frame->camera && options_.streams.images) {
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
  // Every sample after the last frame's time belongs to it: its Fill reads each stream to
  // the end, so every damaged row is reported (or counted) by the time Next returns false.
  return true;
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
  if (!PathExists(fs::path(dir) / "events.csv")) return {};  // a recording without kidnaps may leave it out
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
