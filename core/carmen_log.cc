#include "core/carmen_log.h"

#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>

#include "core/angles.h"
#include "core/csv.h"
#include "core/error.h"

namespace semloc {
namespace {

// Lines of a plain or gzip file (zlib reads both).
class LineReader {
 public:
  explicit LineReader(const std::string& path) : path_(path), file_(gzopen(path.c_str(), "rb")) {
    if (!file_) throw InputError(path, 0, "cannot open the log");
  }
  ~LineReader() { gzclose(file_); }
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  bool Next(std::string* line) {
    line->clear();
    char buffer[8192];
    while (gzgets(file_, buffer, sizeof buffer)) {
      *line += buffer;
      if (!line->empty() && line->back() == '\n') break;
    }
    int err = Z_OK;
    gzerror(file_, &err);
    if (err != Z_OK && err != Z_STREAM_END) throw InputError(path_, line_ + 1, "damaged compressed data");
    if (line->empty()) return false;
    ++line_;
    while (!line->empty() && (line->back() == '\n' || line->back() == '\r')) line->pop_back();
    return true;
  }
  int line() const { return line_; }

 private:
  std::string path_;
  gzFile file_;
  int line_ = 0;
};

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> f;
  std::istringstream in(line);
  for (std::string w; in >> w;) f.push_back(std::move(w));
  return f;
}

double Number(const std::string& path, int line, const std::string& type, const std::string& field, int index) {
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(field.c_str(), &end);
  // ERANGE on underflow (a subnormal or smaller) still gives the nearest number: keep it.
  const bool overflow = errno == ERANGE && std::isinf(v);
  if (end == field.c_str() || *end != '\0' || overflow) {
    throw InputError(path, line, type + ": field " + std::to_string(index) + " '" + field + "' is not a number");
  }
  return v;
}

// The value of PARAM `name` as a positive finite number, if there is one.
std::optional<double> PositiveParam(const CarmenLog& log, const std::string& name) {
  const auto it = log.params.find(name);
  if (it == log.params.end()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(it->second.c_str(), &end);
  if (end == it->second.c_str() || *end != '\0' || !(v > 0) || !std::isfinite(v)) return std::nullopt;
  return v;
}

struct RobotLaserGeometry {
  double start_rad = 0, fov_rad = 0, resolution_rad = 0;
  int beams = 0;
  int line = 0;
};

// The beam angles (CarmenLog::geometry_rule): the options, ROBOTLASER1, PARAM, or the
// front-laser convention.
void DecideGeometry(const CarmenOptions& o, const std::optional<RobotLaserGeometry>& robot_laser, CarmenLog* log) {
  const int n = log->beams;
  if (o.angle_increment_deg) {
    log->angle_increment = *o.angle_increment_deg * kPi / 180;
    log->angle_min = -kPi / 2;
    log->geometry_rule = std::string("--angle-increment, first beam ") +
                         (o.angle_min_deg ? "--angle-min" : "at -90 deg (CARMEN's front laser)");
  } else if (robot_laser && robot_laser->beams == n) {
    log->angle_min = robot_laser->start_rad;
    log->angle_increment = robot_laser->resolution_rad;
    log->geometry_rule = "ROBOTLASER1 (line " + std::to_string(robot_laser->line) + "): start angle, resolution";
  } else {
    const std::optional<double> fov = PositiveParam(*log, "laser_front_laser_fov");
    const std::optional<double> res = PositiveParam(*log, "laser_front_laser_resolution");
    bool decided = false;
    if (fov && res) {
      // CARMEN writes the field of view in radians (3.14159) or degrees (180), the
      // resolution in degrees.
      const double fov_deg = *fov <= 2 * kPi + 1e-3 ? *fov * 180 / kPi : *fov;
      const double steps = fov_deg / *res;
      if (std::abs(steps - std::round(steps)) < 0.02 &&
          (std::lround(steps) == n - 1 || std::lround(steps) == n)) {
        log->angle_increment = *res * kPi / 180;
        log->angle_min = -fov_deg / 2 * kPi / 180;
        log->geometry_rule.clear();
        AppendF(&log->geometry_rule, "PARAM laser_front_laser_fov (%.6g deg) and laser_front_laser_resolution (%.6g deg)",
                fov_deg, *res);
        decided = true;
      }
    }
    if (!decided) {
      const double inc = n % 2 == 1 ? 180.0 / (n - 1) : 180.0 / n;
      log->angle_increment = (n > 1 ? inc : 1.0) * kPi / 180;
      log->angle_min = -kPi / 2;
      log->geometry_rule = std::string("CARMEN front-laser convention: 180 deg from -90 deg, ") +
                           (n % 2 == 1 ? "180 / (n - 1)" : "180 / n") + " for n = " + std::to_string(n) +
                           (fov && res ? " (PARAM laser_front_laser_fov / _resolution do not fit n)" : "");
    }
  }
  if (o.angle_min_deg) log->angle_min = *o.angle_min_deg * kPi / 180;
}

// The scans' times (CarmenLog::time_rule).
void DecideTimes(const CarmenOptions& o, CarmenLog* log) {
  auto increasing = [&](auto get, long* breaks) {
    long b = 0;
    for (size_t k = 1; k < log->scans.size(); ++k)
      if (!(get(log->scans[k]) > get(log->scans[k - 1])) || !std::isfinite(get(log->scans[k]))) ++b;
    if (!log->scans.empty() && !std::isfinite(get(log->scans[0]))) ++b;
    if (breaks) *breaks = b;
    return b == 0;
  };
  const long n = static_cast<long>(log->scans.size());
  if (increasing([](const CarmenScan& s) { return s.ipc_t; }, &log->times_not_increasing)) {
    for (CarmenScan& s : log->scans) s.t = s.ipc_t;
    log->time_rule = "ipc_timestamp";
    return;
  }
  const std::string broken = std::to_string(log->times_not_increasing) + " of " + std::to_string(n) +
                             " scans' ipc_timestamps do not increase";
  if (increasing([](const CarmenScan& s) { return s.logger_t; }, nullptr)) {
    for (CarmenScan& s : log->scans) s.t = s.logger_t;
    log->time_rule = "logger_timestamp (" + broken + ")";
    return;
  }
  for (long k = 0; k < n; ++k) log->scans[k].t = k / o.rate_hz;
  log->time_synthesised = true;
  log->time_rule.clear();
  AppendF(&log->time_rule, "SYNTHESISED at %.6g Hz (--rate) from the scans' order (%s, nor do their logger_timestamps)",
          o.rate_hz, broken.c_str());
}

}  // namespace

bool CarmenOptions::IsValid(std::string* error) const {
  if (angle_min_deg && !std::isfinite(*angle_min_deg)) return ViolatedConstraint(error, "carmen", "angle_min_deg finite");
  if (angle_increment_deg && !(*angle_increment_deg > 0 && *angle_increment_deg <= 360)) {
    return ViolatedConstraint(error, "carmen", "angle_increment_deg in (0, 360]");
  }
  if (!(range_max_m >= 0) || !std::isfinite(range_max_m)) return ViolatedConstraint(error, "carmen", "range_max_m >= 0");
  if (!(rate_hz > 0) || !std::isfinite(rate_hz)) return ViolatedConstraint(error, "carmen", "rate_hz > 0");
  return true;
}

CarmenLog ReadCarmenLog(const std::string& path, const CarmenOptions& options) {
  if (std::string error; !options.IsValid(&error)) throw InputError(path, 0, error);
  CarmenLog log;
  std::optional<RobotLaserGeometry> robot_laser;
  LineReader reader(path);
  std::string text;
  while (reader.Next(&text)) {
    const int ln = reader.line();
    const size_t first = text.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (text[first] == '#') {
      ++log.comments;
      continue;
    }
    const std::vector<std::string> f = Fields(text);
    if (f.empty()) continue;  // only white space (\v, \f and the like, which find_first_not_of missed)
    const std::string& type = f[0];
    auto num = [&](int i) { return Number(path, ln, type, f[i], i); };
    if (type == "PARAM") {
      if (f.size() < 3) throw InputError(path, ln, "PARAM: expected 'PARAM name value ...'");
      log.params[f[1]] = f[2];
    } else if (type == "FLASER") {
      if (f.size() < 2) throw InputError(path, ln, "FLASER: expected the number of readings");
      const double nd = num(1);
      if (nd < 1 || nd != std::floor(nd) || nd > 100000) throw InputError(path, ln, "FLASER: bad number of readings");
      const int n = static_cast<int>(nd);
      // FLASER n r_1..r_n x y theta odom_x odom_y odom_theta ipc_timestamp ipc_hostname logger_timestamp
      if (static_cast<int>(f.size()) != n + 11) {
        throw InputError(path, ln, "FLASER: expected " + std::to_string(n + 11) + " fields for " + std::to_string(n) +
                                       " readings, found " + std::to_string(f.size()));
      }
      if (log.beams != 0 && n != log.beams) {
        throw InputError(path, ln, "FLASER: " + std::to_string(n) + " readings, earlier scans had " +
                                       std::to_string(log.beams));
      }
      log.beams = n;
      CarmenScan s;
      s.line = ln;
      s.ranges.resize(n);
      for (int i = 0; i < n; ++i) s.ranges[i] = static_cast<float>(num(2 + i));
      s.x = num(n + 2), s.y = num(n + 3), s.theta = num(n + 4);
      s.odom_x = num(n + 5), s.odom_y = num(n + 6), s.odom_theta = num(n + 7);
      for (const double v : {s.x, s.y, s.theta, s.odom_x, s.odom_y, s.odom_theta})
        if (!std::isfinite(v)) throw InputError(path, ln, "FLASER: a pose field is not finite");
      s.ipc_t = num(n + 8);
      s.logger_t = num(n + 10);
      if (s.odom_x != s.x || s.odom_y != s.y || s.odom_theta != s.theta) log.has_raw_odometry = true;
      log.scans.push_back(std::move(s));
    } else if (type == "ODOM") {
      // ODOM x y theta tv rv accel ipc_timestamp ipc_hostname logger_timestamp
      if (f.size() != 10) throw InputError(path, ln, "ODOM: expected 10 fields, found " + std::to_string(f.size()));
      CarmenOdom o;
      o.line = ln;
      o.x = num(1), o.y = num(2), o.theta = num(3), o.tv = num(4), o.rv = num(5);
      num(6);
      o.t = num(7);
      num(9);
      if (!log.odom.empty() && !(o.t > log.odom.back().t)) {
        ++log.skipped["ODOM: timestamp not increasing"];
        continue;
      }
      log.odom.push_back(o);
    } else if (type == "ROBOTLASER1") {
      // ROBOTLASER1 laser_type start_angle field_of_view angular_resolution maximum_range
      // accuracy remission_mode num_readings r_1..r_n ... (angles in radians). Only its
      // geometry is used (the scans are FLASER's).
      if (f.size() < 9) throw InputError(path, ln, "ROBOTLASER1: expected at least 9 fields");
      const double start = num(2), fov = num(3), res = num(4), nd = num(8);
      if (!std::isfinite(start) || !(res > 0) || !std::isfinite(res) || !(fov > 0) || nd < 1 || nd > 100000) {
        throw InputError(path, ln, "ROBOTLASER1: start angle, field of view, resolution or readings out of range");
      }
      if (!robot_laser) robot_laser = RobotLaserGeometry{start, fov, res, static_cast<int>(nd), ln};
    } else {
      ++log.skipped[type + " lines"];
    }
  }
  if (log.scans.empty()) throw InputError(path, 0, "no FLASER scans in the log");
  DecideGeometry(options, robot_laser, &log);
  DecideTimes(options, &log);
  log.range_max = options.range_max_m;
  if (log.range_max <= 0) {
    log.range_max = 80;
    if (const std::optional<double> v = PositiveParam(log, "robot_front_laser_max")) log.range_max = *v;
  }
  return log;
}

}  // namespace semloc
