#include "bench/harness/plot.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/csv.h"
#include "core/error.h"

namespace semloc::harness {
namespace {
cv::Scalar Bgr(const std::array<int, 3>& rgb) { return cv::Scalar(rgb[2], rgb[1], rgb[0]); }

cv::Scalar ClassColour(const std::string& c) {
  if (c == "door") return cv::Scalar(30, 105, 210);
  if (c == "window") return cv::Scalar(230, 180, 60);
  if (c == "board") return cv::Scalar(60, 160, 60);
  if (c == "table") return cv::Scalar(40, 40, 180);
  if (c == "chair") return cv::Scalar(180, 60, 160);
  uint32_t h = 2166136261u;
  for (char ch : c) h = (h ^ static_cast<unsigned char>(ch)) * 16777619u;
  return cv::Scalar(60 + h % 150, 60 + (h >> 8) % 150, 60 + (h >> 16) % 150);
}

}  // namespace

void WriteImagePng(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> buffer;
  if (!cv::imencode(".png", image, buffer)) throw InputError(path, 0, "PNG encoding failed");
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(buffer.data()), buffer.size()));
}

void WriteDetectionsPng(const std::string& path, const CameraFrame& frame) {
  cv::Mat img = frame.image.clone();
  const double sx = static_cast<double>(img.cols) / frame.camera.width;
  const double sy = static_cast<double>(img.rows) / frame.camera.height;
  for (const Detection& d : frame.detections) {
    const cv::Scalar colour = ClassColour(d.class_name);
    const int y0 = static_cast<int>(std::lround((d.v - d.h / 2) * sy));
    const int y1 = static_cast<int>(std::lround((d.v + d.h / 2) * sy));
    const double x0 = (d.u - d.w / 2) * sx, x1 = (d.u + d.w / 2) * sx;
    // A box across the seam is drawn in both halves.
    for (double shift : {0.0, -static_cast<double>(img.cols), static_cast<double>(img.cols)}) {
      if (x1 + shift < 0 || x0 + shift >= img.cols) continue;
      cv::rectangle(img, {static_cast<int>(std::lround(x0 + shift)), y0},
                    {static_cast<int>(std::lround(x1 + shift)), y1}, colour, 2);
      cv::putText(img, d.class_name, {static_cast<int>(std::lround(x0 + shift)) + 2, std::max(12, y0 - 4)},
                  cv::FONT_HERSHEY_SIMPLEX, 0.4, colour, 1, cv::LINE_AA);
    }
  }
  WriteImagePng(path, img);
}

void WriteFloorPlanPng(const std::string& path, const FloorPlan& plan, const std::vector<Track>& tracks,
                       const std::string& title) {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  for (const Wall& w : plan.walls)
    for (const auto& p : w.points) {
      x0 = std::min(x0, p.x()), y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x()), y1 = std::max(y1, p.y());
    }
  if (!std::isfinite(x0)) x0 = y0 = 0, x1 = y1 = 1;
  const double span = std::max(x1 - x0, y1 - y0);
  const double scale = std::clamp(1400.0 / std::max(span, 1e-3), 2.0, 80.0);  // px per metre
  const int margin = 40, top = 40, legend = 24 * static_cast<int>(tracks.size());
  const int width = static_cast<int>((x1 - x0) * scale) + 2 * margin;
  const int height = static_cast<int>((y1 - y0) * scale) + 2 * margin + top + legend;
  cv::Mat img(height, std::max(width, 420), CV_8UC3, cv::Scalar(255, 255, 255));
  auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(margin + (p.x() - x0) * scale)),
                     static_cast<int>(std::lround(top + margin + (y1 - p.y()) * scale)));
  };
  for (const MapObject& o : plan.objects) {
    const double c = std::cos(o.yaw), s = std::sin(o.yaw);
    std::vector<cv::Point> poly;
    for (int i = 0; i < 4; ++i) {
      const double lx = (i == 0 || i == 3 ? -0.5 : 0.5) * o.size.x();
      const double ly = (i < 2 ? -0.5 : 0.5) * std::max(o.size.y(), 0.08);
      poly.push_back(px({o.x + c * lx - s * ly, o.y + s * lx + c * ly}));
    }
    cv::fillConvexPoly(img, poly, ClassColour(o.class_name), cv::LINE_AA);
  }
  for (const Wall& w : plan.walls)
    for (size_t i = 0; i + 1 < w.points.size(); ++i)
      cv::line(img, px(w.points[i]), px(w.points[i + 1]), cv::Scalar(0, 0, 0), 2, cv::LINE_AA);
  for (const Track& t : tracks) {
    std::vector<cv::Point> pts;
    for (const auto& p : t.xy) pts.push_back(px(p));
    // Break the polyline at jumps (kidnaps) larger than 1 m.
    size_t start = 0;
    for (size_t i = 1; i <= pts.size(); ++i) {
      if (i == pts.size() || (t.xy[i] - t.xy[i - 1]).norm() > 1.0) {
        if (i - start > 1) {
          cv::polylines(img, std::vector<cv::Point>(pts.begin() + start, pts.begin() + i), false, Bgr(t.rgb), 1,
                        cv::LINE_AA);
        }
        start = i;
      }
    }
  }
  cv::putText(img, title, cv::Point(10, 26), cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  for (size_t i = 0; i < tracks.size(); ++i) {
    const int y = height - legend + 16 + 24 * static_cast<int>(i) - 8;
    cv::line(img, cv::Point(10, y), cv::Point(40, y), Bgr(tracks[i].rgb), 2);
    cv::putText(img, tracks[i].label, cv::Point(48, y + 5), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
  }
  WriteImagePng(path, img);
}

void WriteLinePlotPng(const std::string& path, const std::vector<Series>& series, const std::string& title,
                      const std::string& x_label, const std::string& y_label) {
  const int W = 900, H = 420, L = 70, R = 20, T = 40, B = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double x0 = INFINITY, x1 = -INFINITY, y0 = 0, y1 = -INFINITY;
  for (const Series& s : series)
    for (size_t i = 0; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    }
  if (!std::isfinite(x0) || x1 <= x0) x0 = 0, x1 = 1;
  if (!std::isfinite(y1) || y1 <= y0) y1 = y0 + 1;
  auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(L + (x - x0) / (x1 - x0) * (W - L - R)),
                     static_cast<int>(H - B - (y - y0) / (y1 - y0) * (H - T - B)));
  };
  cv::rectangle(img, px(x0, y0), px(x1, y1), cv::Scalar(0, 0, 0), 1);
  for (int i = 0; i <= 4; ++i) {
    char buf[32];
    const double yv = y0 + (y1 - y0) * i / 4, xv = x0 + (x1 - x0) * i / 4;
    std::snprintf(buf, sizeof buf, "%.3g", yv);
    cv::putText(img, buf, px(x0, yv) + cv::Point(-60, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
    std::snprintf(buf, sizeof buf, "%.3g", xv);
    cv::putText(img, buf, px(xv, y0) + cv::Point(-10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1);
  }
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    for (size_t i = 1; i < s.x.size(); ++i) {
      if (!std::isfinite(s.y[i]) || !std::isfinite(s.y[i - 1])) continue;
      cv::line(img, px(s.x[i - 1], s.y[i - 1]), px(s.x[i], s.y[i]), Bgr(s.rgb), 1, cv::LINE_AA);
    }
    cv::putText(img, s.label, cv::Point(L + 10 + 200 * static_cast<int>(k), T - 8), cv::FONT_HERSHEY_SIMPLEX, 0.45,
                Bgr(s.rgb), 1, cv::LINE_AA);
  }
  cv::putText(img, title, cv::Point(10, 18), cv::FONT_HERSHEY_SIMPLEX, 0.55, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, x_label, cv::Point(W / 2 - 40, H - 12), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
  cv::putText(img, y_label, cv::Point(5, T + 10), cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1);
  WriteImagePng(path, img);
}

}  // namespace semloc::harness
