// CARMEN log files (plain or gzip): FLASER, ODOM and PARAM lines and # comments, as
// written by CARMEN's logger (format in docs/dataset-format.md, "CARMEN logs").
// Policies, for real logs:
//  - a line of another type (NEFF, RLASER, SYNC, ...) is skipped and counted by type;
//  - a FLASER or ODOM line whose timestamp does not increase on the previous kept one of
//    its type is dropped and counted (logs hold repeated and zero timestamps);
//  - a malformed FLASER / ODOM / PARAM line (too few fields, a field that is not a
//    number, a beam count that disagrees with the line) is an InputError naming the line;
//  - FLASER stores no beam angles: they come from CarmenOptions; a reading at or beyond
//    the maximum range (PARAM robot_front_laser_max, else the option) is a no-return.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace semloc {

struct CarmenOptions {
  double angle_min_deg = -90;       // first beam (FLASER's usual 180 deg field of view)
  double angle_increment_deg = 0.5; // between beams; 0: 180 / beams
  double range_max_m = 0;           // 0: PARAM robot_front_laser_max, else 80 m
};

struct CarmenScan {
  double t = 0;                       // ipc_timestamp, s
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
  // True when some scan's odometry fields differ from its pose fields: the log then has
  // raw wheel odometry. Corrected logs store the corrected pose in both.
  bool has_raw_odometry = false;
};

CarmenLog ReadCarmenLog(const std::string& path, const CarmenOptions& options = {});

}  // namespace semloc
