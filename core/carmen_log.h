// CARMEN log files (plain or gzip): FLASER, ODOM, PARAM and ROBOTLASER1 lines and #
// comments, as written by CARMEN's logger (format in docs/dataset-format.md, "CARMEN
// logs"). Policies, for real logs:
//  - a line of another type (NEFF, RLASER, SYNC, ...) is skipped and counted by type;
//  - every FLASER line is a scan, in the log's order. Their times: the ipc_timestamps
//    when they increase from scan to scan; else the logger_timestamps when those do;
//    else synthesised, t_k = k / rate_hz (logs print timestamps with six significant
//    digits, or as 0). CarmenLog::time_rule says which, and how many scans broke it;
//  - an ODOM line (not used for the dataset) whose timestamp does not increase on the
//    previous kept one is dropped and counted;
//  - FLASER stores no beam angles. They come, in this order, from the options, from
//    ROBOTLASER1 lines (start angle, field of view, resolution), from PARAM
//    laser_front_laser_fov / laser_front_laser_resolution, or from CARMEN's front-laser
//    convention: 180 degrees from -90, n beams spaced 180 / (n - 1) for odd n (both ends
//    included, 181, 361), 180 / n for even n (180, 360). CarmenLog::geometry_rule says
//    which;
//  - a reading at or beyond the maximum range (PARAM robot_front_laser_max, else the
//    option) is a no-return;
//  - a malformed line (too few fields, a field that is not a number, a beam count that
//    disagrees with the line, a pose that is not finite) is an InputError naming the line.
//    A subnormal number (an ODOM timestamp of 5.45506e-312 in the Orebro log) is a
//    number.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace semloc {

struct CarmenOptions {
  // The beam geometry; unset: decided from the log (see above). angle_min_deg alone
  // moves the first beam of the decided geometry.
  std::optional<double> angle_min_deg, angle_increment_deg;
  double range_max_m = 0;  // 0: PARAM robot_front_laser_max, else 80 m
  // The scan rate timestamps are synthesised at when the log's do not increase (a
  // guess unless the user states it: corrected logs are subsampled irregularly).
  double rate_hz = 1.0;

  bool IsValid(std::string* error) const;  // Ceres' pattern (core/error.h)
};

struct CarmenScan {
  double t = 0;                       // s (CarmenLog::time_rule)
  double ipc_t = 0, logger_t = 0;     // the line's two timestamps
  double x = 0, y = 0, theta = 0;     // the laser's pose fields (corrected logs: the corrected pose)
  double odom_x = 0, odom_y = 0, odom_theta = 0;
  std::vector<float> ranges;
  int line = 0;
};

struct CarmenOdom {
  double t = 0;
  double x = 0, y = 0, theta = 0, tv = 0, rv = 0;
  int line = 0;
};

struct CarmenLog {
  std::vector<CarmenScan> scans;
  std::vector<CarmenOdom> odom;
  std::map<std::string, std::string> params;
  std::map<std::string, long> skipped;  // "NEFF lines" -> 4791, "FLASER: timestamp not increasing" -> 2
  long comments = 0;
  int beams = 0;
  double angle_min = 0, angle_increment = 0, range_max = 0;  // rad, m
  std::string geometry_rule;  // which rule decided the beam angles, in words
  std::string time_rule;      // "ipc_timestamp", "logger_timestamp ..." or "synthesised ..."
  bool time_synthesised = false;
  long times_not_increasing = 0;  // FLASER lines whose ipc_timestamp did not increase
  // True when some scan's odometry fields differ from its pose fields: the log then has
  // raw wheel odometry. Corrected logs store the corrected pose in both.
  bool has_raw_odometry = false;
};

CarmenLog ReadCarmenLog(const std::string& path, const CarmenOptions& options = {});

}  // namespace semloc
