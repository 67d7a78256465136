#include "localization/reloc/laser_image.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/error.h"

namespace semloc {

bool ValidLaserImageChannels(int channels) {
  return channels == 3 || channels == 6 || channels == 12 || channels == 18;
}

int ScansForChannels(int channels) { return channels <= 6 ? 1 : channels / 6; }

namespace {

// The six channels of one scan into out[0 .. 6 * S * S) (only the first `keep`), the
// scan turned by -rotation.
void ScanChannels(const LaserScan& scan, const LaserImageOptions& o, double rotation, int keep, float* out) {
  const int S = o.size_px;
  const double half = S / 2.0;
  const size_t plane = static_cast<size_t>(S) * S;
  std::fill(out, out + keep * plane, 0.0f);
  cv::Mat free_mask(S, S, CV_8U, cv::Scalar(0)), hit_mask(S, S, CV_8U, cv::Scalar(0));
  const double fov = std::max(1e-9, scan.angle_increment * std::max<size_t>(1, scan.ranges.size() - 1));
  constexpr int kShift = 4;
  for (size_t k = 0; k < scan.ranges.size(); ++k) {
    const float r = scan.ranges[k];
    if (!std::isfinite(r) || r < scan.range_min || r >= scan.range_max) continue;
    const double a = scan.angle_min + k * scan.angle_increment;
    const double px = r * std::cos(a - rotation), py = r * std::sin(a - rotation);
    const double col = half - py / o.m_per_px, row = half - px / o.m_per_px;
    cv::line(free_mask, cv::Point(static_cast<int>(half * (1 << kShift)), static_cast<int>(half * (1 << kShift))),
             cv::Point(static_cast<int>(std::lround(col * (1 << kShift))), static_cast<int>(std::lround(row * (1 << kShift)))),
             cv::Scalar(255), 1, cv::LINE_8, kShift);
    const int c = static_cast<int>(std::floor(col)), rw = static_cast<int>(std::floor(row));
    if (c < 0 || rw < 0 || c >= S || rw >= S) continue;
    const size_t i = static_cast<size_t>(rw) * S + c;
    hit_mask.at<uint8_t>(rw, c) = 255;
    out[i] = std::min(1.0f, out[i] + 0.25f);
    out[plane + i] = std::max(out[plane + i], static_cast<float>(r / scan.range_max));
    out[2 * plane + i] = static_cast<float>((a - scan.angle_min) / fov);
  }
  if (keep < 6) return;
  for (int rw = 0; rw < S; ++rw) {
    for (int c = 0; c < S; ++c) {
      const size_t i = static_cast<size_t>(rw) * S + c;
      const bool hit = hit_mask.at<uint8_t>(rw, c) != 0;
      const bool free = !hit && free_mask.at<uint8_t>(rw, c) != 0;
      out[3 * plane + i] = free ? 1.0f : 0.0f;
      out[4 * plane + i] = hit ? 1.0f : 0.0f;
      out[5 * plane + i] = hit || free ? 0.0f : 1.0f;
    }
  }
}

}  // namespace

double CanonicalRotation(const LaserScan& scan) {
  constexpr int kStep = 2;             // chord between endpoints k - 2 and k + 2
  constexpr double kMaxChordM = 0.5;   // longer chords jump between surfaces
  auto valid = [&](size_t k) {
    const float r = scan.ranges[k];
    return std::isfinite(r) && r >= scan.range_min && r < scan.range_max;
  };
  double c = 0, s = 0;
  for (size_t k = kStep; k + kStep < scan.ranges.size(); ++k) {
    if (!valid(k - kStep) || !valid(k + kStep)) continue;
    const double a0 = scan.angle_min + (k - kStep) * scan.angle_increment;
    const double a1 = scan.angle_min + (k + kStep) * scan.angle_increment;
    const double dx = scan.ranges[k + kStep] * std::cos(a1) - scan.ranges[k - kStep] * std::cos(a0);
    const double dy = scan.ranges[k + kStep] * std::sin(a1) - scan.ranges[k - kStep] * std::sin(a0);
    const double len = std::hypot(dx, dy);
    if (len < 1e-6 || len > kMaxChordM) continue;
    const double dir = std::atan2(dy, dx);
    c += len * std::cos(4 * dir);
    s += len * std::sin(4 * dir);
  }
  if (c == 0 && s == 0) return 0;
  return std::atan2(s, c) / 4;
}

bool LaserImageOptions::IsValid(std::string* error) const {
  if (!ValidLaserImageChannels(channels)) return ViolatedConstraint(error, "image", "channels in {3, 6, 12, 18}");
  if (size_px < 4 || size_px > 1024) return ViolatedConstraint(error, "image", "size_px in [4, 1024]");
  if (!(m_per_px > 0) || !std::isfinite(m_per_px)) return ViolatedConstraint(error, "image", "m_per_px > 0");
  return true;
}

std::vector<float> LaserImage(const std::vector<const LaserScan*>& scans, const LaserImageOptions& o,
                              double* rotation_out) {
  CheckedOptions(o);
  const int need = ScansForChannels(o.channels);
  if (static_cast<int>(scans.size()) != need) throw std::invalid_argument("laser image: wrong number of scans");
  const size_t plane = static_cast<size_t>(o.size_px) * o.size_px;
  const double rotation = o.canonical ? CanonicalRotation(*scans.back()) : 0.0;
  if (rotation_out) *rotation_out = rotation;
  std::vector<float> out(o.channels * plane);
  if (o.channels <= 6) {
    ScanChannels(*scans[0], o, rotation, o.channels, out.data());
  } else {
    for (int s = 0; s < need; ++s) ScanChannels(*scans[s], o, rotation, 6, out.data() + s * 6 * plane);
  }
  return out;
}

}  // namespace semloc
