#include "bench/harness/maps.h"

#include "bench/harness/progress.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "core/angles.h"
#include "core/carmen_log.h"
#include "core/csv.h"
#include "core/output_files.h"
#include "core/dataset.h"
#include "core/error.h"
#include "localization/laser/grid_mapping.h"
#include "core/map_io.h"
#include "sim/sensors/odometry_model.h"
#include "sim/world/scenario.h"

namespace semloc::harness {
namespace {

void CheckYamlName(const std::string& output) {
  if (std::filesystem::path(output).extension() != ".yaml") {
    throw InputError("<command line>", 0, "-o: expected a FILE.yaml (the image is written beside it as FILE.pgm)");
  }
}

long Count(const OccupancyGrid& g, int8_t v) { return std::count(g.cells.begin(), g.cells.end(), v); }

void PrintGrid(const char* what, const OccupancyGrid& g, const std::string& output) {
  std::printf("%s: %d x %d cells of %.3f m, origin (%.3f, %.3f, %.3f); %ld occupied, %ld free, %ld unknown\n"
              "  wrote %s and %s\n",
              what, g.width, g.height, g.resolution_m, g.origin_x, g.origin_y, g.origin_yaw,
              Count(g, OccupancyGrid::kOccupied), Count(g, OccupancyGrid::kFree), Count(g, OccupancyGrid::kUnknown),
              output.c_str(), std::filesystem::path(output).replace_extension(".pgm").c_str());
}

}  // namespace

int RunMapExport(const MapExportArgs& a) {
  CheckYamlName(a.output);
  if (!(a.resolution_m > 0)) throw InputError("<command line>", 0, "--resolution: expected > 0");
  const sim::Scenario s = sim::LoadScenario(a.scenario, a.overrides);
  const double height = s.sensors.laser.enabled ? s.sensors.laser.height_m : 0.3;
  const OccupancyGrid g = RasterizeFloorPlan(s.world, a.resolution_m, height);
  SaveMapServerMap(g, a.output);
  if (!a.quiet) PrintGrid(("semloc map export: " + s.name).c_str(), g, a.output);
  return 0;
}

int RunMapBuild(const MapBuildArgs& a) {
  CheckYamlName(a.output);
  if (!(a.resolution_m > 0) || !(a.max_range_m > 0)) {
    throw InputError("<command line>", 0, "--resolution and --max-range: expected > 0");
  }
  DatasetReader reader(a.dataset);
  if (!reader.meta().laser) throw InputError(a.dataset + "/meta.json", 0, "the dataset has no laser");
  const std::vector<GroundTruthPose> truth = ReadGroundTruth(a.dataset);
  std::vector<LaserScan> scans;
  std::vector<Eigen::Vector3d> poses;
  SensorFrame f;
  size_t k = 0;
  Progress progress("semloc map build: reading", static_cast<long>(truth.size()), "frames", a.quiet);
  while (reader.Next(&f)) {
    progress.Advance();
    if (k >= truth.size()) throw InputError(a.dataset + "/groundtruth.tum", 0, "fewer poses than frames");
    if (f.scan) {
      scans.push_back(*f.scan);
      poses.emplace_back(truth[k].position.x(), truth[k].position.y(), truth[k].yaw);
    }
    ++k;
  }
  if (scans.empty()) throw InputError(a.dataset, 0, "no laser scans to build a map from");
  GridMappingOptions o;
  o.resolution_m = a.resolution_m;
  o.max_range_m = a.max_range_m;
  const auto t0 = std::chrono::steady_clock::now();
  const OccupancyGrid g = BuildOccupancyGrid(scans, poses, o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  SaveMapServerMap(g, a.output);
  if (!a.quiet) {
    std::printf("semloc map build: %zu scans with known poses (groundtruth.tum), log-odds, in %.2f s\n", scans.size(),
                seconds);
    PrintGrid("  map", g, a.output);
  }
  return 0;
}

std::vector<GeometryScore> ScoreCarmenGeometries(const CarmenLog& log, int max_scans) {
  const int n = log.beams;
  std::vector<double> increments_deg = {0.25, 0.5, 1.0, 180.0 / n};
  if (n > 1) increments_deg.push_back(180.0 / (n - 1));
  std::sort(increments_deg.begin(), increments_deg.end());
  increments_deg.erase(std::unique(increments_deg.begin(), increments_deg.end(),
                                   [](double a, double b) { return std::abs(a - b) < 1e-9; }),
                       increments_deg.end());
  const size_t total = log.scans.size();
  const size_t use = std::min<size_t>(total, static_cast<size_t>(std::max(1, max_scans)));
  std::vector<Eigen::Vector3d> poses;
  for (size_t i = 0; i < use; ++i) {
    const CarmenScan& c = log.scans[i * total / use];
    poses.emplace_back(c.x, c.y, c.theta);
  }
  GridMappingOptions mapping;
  mapping.max_range_m = std::min(log.range_max, 30.0);
  std::vector<std::pair<double, double>> candidates;  // (first, increment)
  for (const double inc_deg : increments_deg) {
    const double inc = inc_deg * kPi / 180;
    for (const double first : {-kPi / 2, -inc * (n - 1) / 2}) candidates.emplace_back(first, inc);
  }
  candidates.emplace_back(log.angle_min, log.angle_increment);  // the decided one, always
  std::sort(candidates.begin(), candidates.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first < b.first;
  });
  std::vector<GeometryScore> scores;
  for (const auto& [first, inc] : candidates) {
    const bool seen = std::any_of(scores.begin(), scores.end(), [&, f = first, i = inc](const GeometryScore& g) {
      return std::abs(g.angle_min - f) < 1e-6 && std::abs(g.angle_increment - i) < 1e-9;
    });
    if (seen) continue;  // e.g. n odd and 180 / (n - 1): the centred fan starts at -90 too
    std::vector<LaserScan> scans;
    for (size_t i = 0; i < use; ++i) {
      const CarmenScan& c = log.scans[i * total / use];
      LaserScan s;
      s.angle_min = first, s.angle_increment = inc, s.range_min = 0, s.range_max = log.range_max;
      s.ranges = c.ranges;
      scans.push_back(std::move(s));
    }
    const OccupancyGrid g = BuildOccupancyGrid(scans, poses, mapping);
    // Held out: the map of the even scans, and how far the odd scans' endpoints fall
    // from its nearest occupied cell (truncated at 0.5 m).
    std::vector<LaserScan> even_scans;
    std::vector<Eigen::Vector3d> even_poses;
    for (size_t i = 0; i < scans.size(); i += 2) even_scans.push_back(scans[i]), even_poses.push_back(poses[i]);
    const OccupancyGrid e = BuildOccupancyGrid(even_scans, even_poses, mapping);
    const std::vector<float> dist = ObstacleDistanceCells(e);
    double sum = 0;
    long count = 0;
    for (size_t i = 1; i < scans.size(); i += 2) {
      const LaserScan& sc = scans[i];
      for (size_t b = 0; b < sc.ranges.size(); ++b) {
        const double r = sc.ranges[b];
        if (!(r > 0) || r >= mapping.max_range_m) continue;
        const double a = poses[i].z() + sc.angle_min + b * sc.angle_increment;
        int cx, cy;
        double d = 0.5;
        if (e.CellOf(poses[i].x() + r * std::cos(a), poses[i].y() + r * std::sin(a), &cx, &cy)) {
          d = std::min(0.5, dist[static_cast<size_t>(cy) * e.width + cx] * e.resolution_m);
        }
        sum += d, ++count;
      }
    }
    scores.push_back({first, inc, count ? sum / count : 0.5, Count(g, OccupancyGrid::kOccupied)});
  }
  return scores;
}

int RunImportCarmen(const ImportCarmenArgs& a) {
  CarmenOptions co;
  co.angle_min_deg = a.angle_min_deg;
  co.angle_increment_deg = a.angle_increment_deg;
  co.range_max_m = a.range_max_m;
  co.rate_hz = a.rate_hz;
  if (std::string error; !co.IsValid(&error)) {
    const char* option = error.find("range_max") != std::string::npos       ? "--range-max"
                         : error.find("angle_min") != std::string::npos     ? "--angle-min"
                         : error.find("angle_increment") != std::string::npos ? "--angle-increment"
                                                                               : "--rate";
    throw InputError("<command line>", 0, std::string(option) + ": " + error);
  }
  CarmenLog log = ReadCarmenLog(a.log, co);
  if (a.estimate_geometry) {
    const std::vector<GeometryScore> scores = ScoreCarmenGeometries(log);
    const auto best = std::min_element(scores.begin(), scores.end(), [](const GeometryScore& x, const GeometryScore& y) {
      return x.held_out_m < y.held_out_m;
    });
    auto decided = [&](const GeometryScore& g) {
      return std::abs(g.angle_increment - log.angle_increment) < 1e-9 && std::abs(g.angle_min - log.angle_min) < 1e-6;
    };
    const auto mine = std::find_if(scores.begin(), scores.end(), decided);
    if (!a.quiet) {
      std::printf("semloc import carmen --estimate-geometry: mean distance of every other scan's endpoints from the map "
                  "of the rest (up to 400 scans along the logged poses; smaller: the scans agree)\n");
      for (const GeometryScore& g : scores) {
        std::printf("  increment %.4f deg, first beam %8.3f deg: %.4f m (%ld occupied cells)%s%s\n",
                    g.angle_increment * 180 / kPi, g.angle_min * 180 / kPi, g.held_out_m, g.occupied,
                    &g == &*best ? "  <- best" : "", decided(g) ? "  (decided)" : "");
      }
    }
    // The decided geometry stands unless another agrees clearly better (by 5 %).
    if (mine == scores.end() || mine->held_out_m > 1.05 * best->held_out_m) {
      std::fprintf(stderr, "warning: %s: the scans agree best with increment %.4f deg, first beam %.3f deg (%.4f m), not "
                   "with the geometry the log's rule decided (%s: increment %.4f deg, first beam %.3f deg%s); using the "
                   "best\n",
                   a.log.c_str(), best->angle_increment * 180 / kPi, best->angle_min * 180 / kPi, best->held_out_m,
                   log.geometry_rule.c_str(), log.angle_increment * 180 / kPi, log.angle_min * 180 / kPi,
                   mine == scores.end() ? "" : (", " + std::to_string(mine->held_out_m) + " m").c_str());
      log.angle_increment = best->angle_increment, log.angle_min = best->angle_min;
      log.geometry_rule = "--estimate-geometry: the scans agree best";
    } else if (!a.quiet) {
      std::printf("  the decided geometry is within 5 %% of the best: kept\n");
    }
  }
  if (log.time_synthesised) {
    std::fprintf(stderr, "warning: %s: timestamps %s\n", a.log.c_str(), log.time_rule.c_str());
  }
  DatasetMeta meta;
  meta.scenario = "carmen:" + std::filesystem::path(a.log).filename().string();
  meta.seed = a.seed;
  meta.duration_s = log.scans.back().t - log.scans.front().t;
  meta.laser = LaserInfo{log.angle_min, log.angle_increment, 0.0, log.range_max, log.beams};
  meta.odometry = true;
  meta.storage = a.format;
  StagedDirectory out(a.output);  // the dataset appears whole or not at all
  DatasetWriter writer(meta, FloorPlan{}, out.path());
  sim::OdometrySpec spec;
  spec.alpha1 = a.alpha1, spec.alpha2 = a.alpha2, spec.alpha3 = a.alpha3, spec.alpha4 = a.alpha4;
  sim::OdometryModel odometry(spec, a.seed);
  long returns = 0, no_return = 0;
  double min_r = INFINITY, max_r = 0, sum_r = 0;
  for (size_t k = 0; k < log.scans.size(); ++k) {
    const CarmenScan& c = log.scans[k];
    SensorFrame frame;
    frame.index = static_cast<int64_t>(k);
    frame.t = c.t;
    LaserScan scan;
    scan.t = c.t;
    scan.angle_min = log.angle_min, scan.angle_increment = log.angle_increment;
    scan.range_min = 0, scan.range_max = log.range_max;
    scan.ranges = c.ranges;
    for (float r : c.ranges) {
      if (std::isfinite(r) && r < log.range_max) {
        ++returns, sum_r += r, min_r = std::min<double>(min_r, r), max_r = std::max<double>(max_r, r);
      } else {
        ++no_return;
      }
    }
    frame.scan = std::move(scan);
    if (log.has_raw_odometry) {
      frame.odom.push_back({c.t, c.odom_x, c.odom_y, c.odom_theta});
    } else {
      // Odometry from the pose difference in the previous pose's frame, with noise.
      Eigen::Vector3d body = Eigen::Vector3d::Zero();
      if (k > 0) {
        const CarmenScan& p = log.scans[k - 1];
        const double dx = c.x - p.x, dy = c.y - p.y, cs = std::cos(p.theta), sn = std::sin(p.theta);
        body = {cs * dx + sn * dy, -sn * dx + cs * dy, AngleDiff(c.theta, p.theta)};
      }
      frame.odom.push_back(odometry.Step(c.t, body));
    }
    GroundTruthPose truth;
    truth.t = c.t;
    truth.position = {c.x, c.y, 0};
    truth.yaw = c.theta;
    writer.Add(frame, truth);
  }
  writer.Finish();
  out.Commit();
  if (!a.quiet) {
    std::printf("semloc import carmen: %s -> %s\n", a.log.c_str(), a.output.c_str());
    std::printf("  %zu FLASER scans of %d beams (angle_min %.2f deg, increment %.4f deg, max range %.2f m), "
                "%.1f s, %zu ODOM lines kept, %zu PARAM, %ld comments\n",
                log.scans.size(), log.beams, log.angle_min * 180 / kPi, log.angle_increment * 180 / kPi,
                log.range_max, meta.duration_s, log.odom.size(), log.params.size(), log.comments);
    std::printf("  beam geometry: %s\n", log.geometry_rule.c_str());
    std::printf("  timestamps: %s\n", log.time_rule.c_str());
    std::printf("  ranges: %ld returns (min %.2f, mean %.2f, max %.2f m), %ld no-returns (>= max range)\n", returns,
                min_r, returns ? sum_r / returns : 0.0, max_r, no_return);
    for (const auto& [what, n] : log.skipped) std::printf("  skipped: %s: %ld\n", what.c_str(), n);
    if (log.has_raw_odometry) {
      std::printf("  odometry: the FLASER lines' raw odometry fields\n");
    } else {
      std::printf("  odometry: SIMULATED from the pose differences with the odometry noise model (alpha %.3g %.3g "
                  "%.3g %.3g, seed %llu): this log stores the corrected pose in its odometry fields too\n",
                  a.alpha1, a.alpha2, a.alpha3, a.alpha4, static_cast<unsigned long long>(a.seed));
    }
    std::printf("  ground truth: the logged (corrected) poses\n");
  }
  return 0;
}

int RunImportRosbag(const ImportRosbagArgs& a) {
  const RosbagImport in = ReadRosbag(a.bag, a.topics, a.strict);
  StagedDirectory out(a.output);  // the dataset appears whole or not at all
  DatasetMeta meta = in.meta;
  meta.storage = a.format;
  DatasetWriter writer(meta, FloorPlan{}, out.path());
  for (size_t k = 0; k < in.frames.size(); ++k) {
    if (in.truth.empty()) {
      writer.Add(in.frames[k]);
    } else {
      writer.Add(in.frames[k], in.truth[k], &in.truth_orientation[k]);
    }
  }
  writer.Finish();
  out.Commit();
  if (in.mount_rule.rfind("NO tf", 0) == 0) std::fprintf(stderr, "warning: %s: %s\n", a.bag.c_str(), in.mount_rule.c_str());
  if (in.truth.empty()) {
    std::fprintf(stderr, "warning: %s: no %s topic: the dataset has no ground truth, so semloc run cannot score it\n",
                 a.bag.c_str(), a.topics.truth.c_str());
  }
  if (a.quiet) return 0;
  const LaserInfo& l = *in.meta.laser;
  long scans = 0;
  for (const SensorFrame& f : in.frames) scans += f.scan ? 1 : 0;
  std::printf("semloc import rosbag: %s -> %s\n", a.bag.c_str(), a.output.c_str());
  for (const auto& [topic, n] : in.messages) std::printf("  %s: %ld messages\n", topic.c_str(), n);
  std::printf("  %zu frames (%s), %ld scans of %d beams (angle_min %.2f deg, increment %.4f deg, ranges %.2f-%.2f m), "
              "%.1f s\n",
              in.frames.size(), in.frame_rule.c_str(), scans, l.beams, l.angle_min * 180 / kPi,
              l.angle_increment * 180 / kPi, l.range_min, l.range_max, in.meta.duration_s);
  std::printf("  laser mounting: %s: x %.3f m, y %.3f m, yaw %.2f deg\n", in.mount_rule.c_str(), l.mount_x, l.mount_y,
              l.mount_yaw * 180 / kPi);
  std::printf("  timestamps: %s\n", in.time_rule.c_str());
  std::printf("  scenario, seed and geometry: %s\n", in.meta_rule.c_str());
  for (const auto& [what, n] : in.skipped) std::printf("  skipped or fixed: %s: %ld\n", what.c_str(), n);
  return 0;
}

int RunExportRosbag(const ExportRosbagArgs& a) {
  const RosbagExport r = WriteRosbag(a.dataset, a.output, a.topics);
  if (!a.quiet) {
    std::printf("semloc export rosbag: %s -> %s\n  %ld scans on %s, %ld odometry on %s, %ld IMU on %s, %ld ground-truth "
                "poses on %s, the laser's mounting on %s, meta.json on %s\n",
                a.dataset.c_str(), a.output.c_str(), r.scans, a.topics.scan.c_str(), r.odometry, a.topics.odom.c_str(),
                r.imu, a.topics.imu.c_str(), r.truth, a.topics.truth.c_str(), a.topics.tf_static.c_str(),
                a.topics.meta.c_str());
  }
  return 0;
}

}  // namespace semloc::harness
