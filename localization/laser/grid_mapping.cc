#include "localization/laser/grid_mapping.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/error.h"

namespace semloc {
namespace {

bool UsableReturn(const LaserScan& s, float r, double max_range) {
  return std::isfinite(r) && r >= s.range_min && r < s.range_max && r <= max_range;
}

}  // namespace

bool GridMappingOptions::IsValid(std::string* error) const {
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(resolution_m)) return ViolatedConstraint(error, "mapping", "resolution_m > 0");
  if (!positive(log_odds_occupied)) return ViolatedConstraint(error, "mapping", "log_odds_occupied > 0");
  if (!(log_odds_free < 0) || !std::isfinite(log_odds_free)) return ViolatedConstraint(error, "mapping", "log_odds_free < 0");
  if (!positive(log_odds_clamp)) return ViolatedConstraint(error, "mapping", "log_odds_clamp > 0");
  if (!positive(max_range_m)) return ViolatedConstraint(error, "mapping", "max_range_m > 0");
  if (!(margin_m >= 0) || !std::isfinite(margin_m)) return ViolatedConstraint(error, "mapping", "margin_m >= 0");
  if (!(free_p > 0 && free_p < occupied_p && occupied_p < 1)) {
    return ViolatedConstraint(error, "mapping", "0 < free_p < occupied_p < 1");
  }
  return true;
}

OccupancyGrid BuildOccupancyGrid(const std::vector<LaserScan>& scans, const std::vector<Eigen::Vector3d>& poses,
                                 const GridMappingOptions& o) {
  CheckedOptions(o);
  if (scans.size() != poses.size()) throw std::invalid_argument("BuildOccupancyGrid: one pose per scan");
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = Eigen::Vector2d::Constant(-INFINITY);
  auto endpoint = [](const Eigen::Vector3d& p, const LaserScan& s, size_t i, float r) {
    const double a = p.z() + s.angle_min + i * s.angle_increment;
    return Eigen::Vector2d(p.x() + r * std::cos(a), p.y() + r * std::sin(a));
  };
  for (size_t k = 0; k < scans.size(); ++k) {
    lo = lo.cwiseMin(poses[k].head<2>()), hi = hi.cwiseMax(poses[k].head<2>());
    for (size_t i = 0; i < scans[k].ranges.size(); ++i) {
      const float r = scans[k].ranges[i];
      if (!UsableReturn(scans[k], r, o.max_range_m)) continue;
      const Eigen::Vector2d e = endpoint(poses[k], scans[k], i, r);
      lo = lo.cwiseMin(e), hi = hi.cwiseMax(e);
    }
  }
  OccupancyGrid g;
  g.resolution_m = o.resolution_m;
  if (scans.empty()) return g;
  g.origin_x = std::floor((lo.x() - o.margin_m) / o.resolution_m) * o.resolution_m;
  g.origin_y = std::floor((lo.y() - o.margin_m) / o.resolution_m) * o.resolution_m;
  g.width = static_cast<int>(std::ceil((hi.x() + o.margin_m - g.origin_x) / o.resolution_m));
  g.height = static_cast<int>(std::ceil((hi.y() + o.margin_m - g.origin_y) / o.resolution_m));
  cv::Mat logodds(g.height, g.width, CV_32F, cv::Scalar(0));
  const float lf = static_cast<float>(o.log_odds_free), lo_occ = static_cast<float>(o.log_odds_occupied);
  const float clamp = static_cast<float>(o.log_odds_clamp);
  auto cell = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::floor((p.x() - g.origin_x) / o.resolution_m)),
                     static_cast<int>(std::floor((p.y() - g.origin_y) / o.resolution_m)));
  };
  for (size_t k = 0; k < scans.size(); ++k) {
    const cv::Point from = cell(poses[k].head<2>());
    for (size_t i = 0; i < scans[k].ranges.size(); ++i) {
      const float r = scans[k].ranges[i];
      if (!UsableReturn(scans[k], r, o.max_range_m)) continue;
      const cv::Point to = cell(endpoint(poses[k], scans[k], i, r));
      cv::LineIterator line(logodds, from, to, 8);
      for (int j = 0; j < line.count; ++j, ++line) {
        float& l = *reinterpret_cast<float*>(*line);
        l = std::clamp(l + (j + 1 == line.count ? lo_occ : lf), -clamp, clamp);
      }
    }
  }
  g.cells.resize(static_cast<size_t>(g.width) * g.height);
  for (int cy = 0; cy < g.height; ++cy) {
    for (int cx = 0; cx < g.width; ++cx) {
      const double p = 1 - 1 / (1 + std::exp(static_cast<double>(logodds.at<float>(cy, cx))));
      g.cells[static_cast<size_t>(cy) * g.width + cx] =
          p > o.occupied_p ? OccupancyGrid::kOccupied : p < o.free_p ? OccupancyGrid::kFree : OccupancyGrid::kUnknown;
    }
  }
  return g;
}

}  // namespace semloc
