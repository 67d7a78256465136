#include "core/carmen_log.h"

#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>

#include "core/angles.h"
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
  if (end == field.c_str() || *end != '\0' || errno == ERANGE) {
    throw InputError(path, line, type + ": field " + std::to_string(index) + " '" + field + "' is not a number");
  }
  return v;
}

}  // namespace

CarmenLog ReadCarmenLog(const std::string& path, const CarmenOptions& options) {
  CarmenLog log;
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
      s.t = num(n + 8);
      num(n + 10);  // logger timestamp: validated, not used
      if (!log.scans.empty() && !(s.t > log.scans.back().t)) {
        ++log.skipped["FLASER: timestamp not increasing"];
        continue;
      }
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
    } else {
      ++log.skipped[type + " lines"];
    }
  }
  if (log.scans.empty()) throw InputError(path, 0, "no FLASER scans in the log");
  log.angle_min = options.angle_min_deg * kPi / 180;
  log.angle_increment =
      (options.angle_increment_deg > 0 ? options.angle_increment_deg : 180.0 / log.beams) * kPi / 180;
  log.range_max = options.range_max_m;
  if (log.range_max <= 0) {
    log.range_max = 80;
    if (auto it = log.params.find("robot_front_laser_max"); it != log.params.end()) {
      char* end = nullptr;
      const double v = std::strtod(it->second.c_str(), &end);
      if (end != it->second.c_str() && *end == '\0' && v > 0) log.range_max = v;
    }
  }
  return log;
}

}  // namespace semloc
