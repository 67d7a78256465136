#include "bench/harness/plot.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/csv.h"
#include "core/output_files.h"
#include "core/error.h"

namespace semloc::harness {
namespace {
cv::Scalar Bgr(const std::array<int, 3>& rgb) { return cv::Scalar(rgb[2], rgb[1], rgb[0]); }

}  // namespace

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

void WriteImagePng(const std::string& path, const cv::Mat& image) {
  std::vector<uchar> buffer;
  if (!cv::imencode(".png", image, buffer)) throw InputError(path, 0, "PNG encoding failed");
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(buffer.data()), buffer.size()));
}

void WriteDetectionsPng(const std::string& path, const CameraFrame& frame) { WriteImagePng(path, DrawDetections(frame)); }

cv::Mat DrawDetections(const CameraFrame& frame) {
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
  return img;
}

void DrawFloorPlan(cv::Mat* img, const FloorPlan& plan, const std::function<cv::Point(const Eigen::Vector2d&)>& px,
                   int wall_thickness) {
  for (const MapObject& o : plan.objects) {
    const double c = std::cos(o.yaw), s = std::sin(o.yaw);
    std::vector<cv::Point> poly;
    for (int i = 0; i < 4; ++i) {
      const double lx = (i == 0 || i == 3 ? -0.5 : 0.5) * o.size.x();
      const double ly = (i < 2 ? -0.5 : 0.5) * std::max(o.size.y(), 0.08);
      poly.push_back(px({o.x + c * lx - s * ly, o.y + s * lx + c * ly}));
    }
    cv::fillConvexPoly(*img, poly, ClassColour(o.class_name), cv::LINE_AA);
  }
  for (const Wall& w : plan.walls)
    for (size_t i = 0; i + 1 < w.points.size(); ++i)
      cv::line(*img, px(w.points[i]), px(w.points[i + 1]), cv::Scalar(0, 0, 0), wall_thickness, cv::LINE_AA);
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
  DrawFloorPlan(&img, plan, px, 2);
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

std::array<int, 3> PaletteColour(size_t i) {
  // Okabe & Ito, "Color Universal Design" (2008): blue, vermillion, bluish green, orange,
  // reddish purple, sky blue, yellow, black.
  static const std::array<int, 3> k[] = {{0, 114, 178},  {213, 94, 0},   {0, 158, 115}, {230, 159, 0},
                                         {204, 121, 167}, {86, 180, 233}, {240, 228, 66}, {0, 0, 0}};
  return k[i % 8];
}

std::vector<double> NiceTicks(double* lo, double* hi, int target) {
  if (!std::isfinite(*lo) || !std::isfinite(*hi)) *lo = 0, *hi = 1;
  if (!(*hi > *lo)) *hi = *lo + (*lo == 0 ? 1 : std::abs(*lo) * 0.1);
  const double raw = (*hi - *lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = 10 * mag;
  for (double m : {1.0, 2.0, 5.0})
    if (m * mag >= raw * (1 - 1e-9)) {
      step = m * mag;
      break;
    }
  const double first = std::floor(*lo / step + 1e-9), last = std::ceil(*hi / step - 1e-9);
  *lo = first * step, *hi = last * step;
  std::vector<double> ticks;
  for (double k = first; k <= last + 1e-9; k += 1) ticks.push_back(k * step);
  return ticks;
}

namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kTextScale = 0.45;

cv::Size TextSize(const std::string& t, double scale = kTextScale) {
  int baseline = 0;
  cv::Size s = cv::getTextSize(t, kFont, scale, 1, &baseline);
  s.height += baseline;
  return s;
}

void Text(cv::Mat* img, const std::string& t, cv::Point at, double scale = kTextScale,
          cv::Scalar colour = cv::Scalar(0, 0, 0)) {
  cv::putText(*img, t, at, kFont, scale, colour, 1, cv::LINE_AA);
}

// One axis: its data range mapped to pixels, ticks and their labels.
struct Axis {
  bool log = false;
  double lo = 0, hi = 1;  // in axis units (log10 of the data on a log axis)
  std::vector<double> ticks, minor;
  std::vector<std::string> labels;

  void Build(double data_lo, double data_hi, bool logarithmic, bool from_zero, int target) {
    log = logarithmic;
    if (log) {
      lo = std::floor(std::log10(data_lo) + 1e-9), hi = std::ceil(std::log10(data_hi) - 1e-9);
      if (hi <= lo) hi = lo + 1;
      for (double k = lo; k <= hi + 1e-9; k += 1) {
        ticks.push_back(k);
        char buf[32];
        if (std::abs(k) <= 5) std::snprintf(buf, sizeof buf, "%g", std::pow(10.0, k));
        else std::snprintf(buf, sizeof buf, "1e%d", static_cast<int>(k));
        labels.push_back(buf);
        for (int m = 2; m <= 9 && k < hi; ++m) minor.push_back(k + std::log10(m));
      }
      return;
    }
    lo = from_zero ? std::min(0.0, data_lo) : data_lo, hi = data_hi;
    ticks = NiceTicks(&lo, &hi, target);
    const double step = ticks.size() > 1 ? ticks[1] - ticks[0] : 1;
    const int decimals = std::max(0, -static_cast<int>(std::floor(std::log10(step) + 1e-9)));
    for (double t : ticks) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(t) < step * 1e-9 ? 0.0 : t);
      labels.push_back(buf);
    }
  }
  double Map(double v) const { return log ? std::log10(v) : v; }
  bool Valid(double v) const { return std::isfinite(v) && (!log || v > 0); }
};

}  // namespace

cv::Mat DrawLinePlot(const std::vector<Series>& series, const std::string& title, const PlotAxes& axes, int W,
                     int H) {
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  // Data ranges (intervals included).
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY, xpos = INFINITY, ypos = INFINITY;
  for (const Series& s : series)
    for (size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      if (s.x[i] > 0) xpos = std::min(xpos, s.x[i]);
      for (double y : {s.y[i], i < s.lo.size() ? s.lo[i] : NAN, i < s.hi.size() ? s.hi[i] : NAN}) {
        if (!std::isfinite(y)) continue;
        y0 = std::min(y0, y), y1 = std::max(y1, y);
        if (y > 0) ypos = std::min(ypos, y);
      }
    }
  if (!std::isfinite(x0)) x0 = 0, x1 = 1;
  if (!std::isfinite(y0)) y0 = 0, y1 = 1;
  const bool log_x = axes.auto_log_x && x0 > 0 && x1 / x0 >= 100;
  const bool log_y = axes.auto_log_y && y0 > 0 && y1 / y0 >= 100;
  Axis ax, ay;
  ax.Build(log_x ? xpos : x0, x1, log_x, false, 6);
  ay.Build(log_y ? ypos : y0, y1, log_y, axes.y_from_zero, 5);
  // Margins from what they hold: the rotated y label and the widest y tick label on the
  // left, x tick labels and the x label below.
  int tick_w = 0;
  for (const std::string& l : ay.labels) tick_w = std::max(tick_w, TextSize(l).width);
  const int text_h = TextSize("0").height;
  // The last x tick label is centred on the right edge: room for its half.
  const int R = std::max(24, (ax.labels.empty() ? 0 : TextSize(ax.labels.back()).width / 2) + 8);
  const int L = 10 + (axes.y_label.empty() ? 0 : text_h + 10) + tick_w + 8, T = 40;
  const int B = 10 + text_h + (axes.x_label.empty() ? 0 : text_h + 12) + 8;
  const cv::Rect area(L, T, W - L - R, H - T - B);
  auto px = [&](double x) { return area.x + (ax.Map(x) - ax.lo) / (ax.hi - ax.lo) * area.width; };
  auto py = [&](double y) { return area.y + area.height - (ay.Map(y) - ay.lo) / (ay.hi - ay.lo) * area.height; };
  auto plot_point = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(px(x))), static_cast<int>(std::lround(py(y))));
  };
  const auto& pt = plot_point;
  // Grid (minor decades lighter), then the frame and the tick labels.
  const cv::Scalar grid(225, 225, 225), minor_grid(242, 242, 242);
  auto vline = [&](double a, const cv::Scalar& c) {
    const int x = static_cast<int>(std::lround(area.x + (a - ax.lo) / (ax.hi - ax.lo) * area.width));
    cv::line(img, {x, area.y}, {x, area.y + area.height}, c, 1);
    return x;
  };
  auto hline = [&](double a, const cv::Scalar& c) {
    const int y = static_cast<int>(std::lround(area.y + area.height - (a - ay.lo) / (ay.hi - ay.lo) * area.height));
    cv::line(img, {area.x, y}, {area.x + area.width, y}, c, 1);
    return y;
  };
  for (double m : ax.minor) vline(m, minor_grid);
  for (double m : ay.minor) hline(m, minor_grid);
  for (size_t i = 0; i < ax.ticks.size(); ++i) {
    const int x = vline(ax.ticks[i], grid);
    const cv::Size s = TextSize(ax.labels[i]);
    Text(&img, ax.labels[i], {x - s.width / 2, area.y + area.height + 8 + text_h - 3});
  }
  for (size_t i = 0; i < ay.ticks.size(); ++i) {
    const int y = hline(ay.ticks[i], grid);
    const cv::Size s = TextSize(ay.labels[i]);
    Text(&img, ay.labels[i], {area.x - 8 - s.width, y + text_h / 2 - 3});
  }
  cv::rectangle(img, area, cv::Scalar(90, 90, 90), 1);
  // Intervals (bars with caps on sparse curves, a light band on dense ones), then lines
  // and markers. Sparse series with intervals are dodged a few pixels apart so that
  // bars at the same x do not hide each other.
  bool bars = false;
  for (const Series& s : series) bars = bars || (s.x.size() <= 30 && !s.lo.empty());
  for (size_t k = 0; k < series.size(); ++k) {
    const Series& s = series[k];
    const cv::Scalar colour = Bgr(s.rgb);
    const bool sparse = s.x.size() <= 30;
    const cv::Point dodge(bars && sparse ? static_cast<int>(std::lround((k - (series.size() - 1) / 2.0) * 6)) : 0, 0);
    auto at = [&](double x, double y) { return plot_point(x, y) + dodge; };
    const size_t n = std::min(s.x.size(), s.y.size());
    if (s.lo.size() >= n && s.hi.size() >= n) {
      if (sparse) {
        for (size_t i = 0; i < n; ++i) {
          if (!ax.Valid(s.x[i]) || !ay.Valid(s.lo[i]) || !ay.Valid(s.hi[i])) continue;
          const cv::Point a = at(s.x[i], s.lo[i]), b = at(s.x[i], s.hi[i]);
          cv::line(img, a, b, colour, 1, cv::LINE_AA);
          cv::line(img, a - cv::Point(4, 0), a + cv::Point(4, 0), colour, 1, cv::LINE_AA);
          cv::line(img, b - cv::Point(4, 0), b + cv::Point(4, 0), colour, 1, cv::LINE_AA);
        }
      } else {
        cv::Mat band = img.clone();
        for (size_t i = 1; i < n; ++i) {
          if (!ax.Valid(s.x[i - 1]) || !ax.Valid(s.x[i]) || !ay.Valid(s.lo[i - 1]) || !ay.Valid(s.hi[i - 1]) ||
              !ay.Valid(s.lo[i]) || !ay.Valid(s.hi[i]))
            continue;
          const std::vector<cv::Point> quad = {at(s.x[i - 1], s.lo[i - 1]), at(s.x[i], s.lo[i]), at(s.x[i], s.hi[i]),
                                               at(s.x[i - 1], s.hi[i - 1])};
          cv::fillConvexPoly(band, quad, colour, cv::LINE_AA);
        }
        cv::addWeighted(band, 0.25, img, 0.75, 0, img);
      }
    }
    for (size_t i = 1; i < n; ++i) {
      if (!ax.Valid(s.x[i - 1]) || !ax.Valid(s.x[i]) || !ay.Valid(s.y[i - 1]) || !ay.Valid(s.y[i])) continue;
      cv::line(img, at(s.x[i - 1], s.y[i - 1]), at(s.x[i], s.y[i]), colour, sparse ? 2 : 1, cv::LINE_AA);
    }
    if (sparse) {
      for (size_t i = 0; i < n; ++i) {
        if (!ax.Valid(s.x[i]) || !ay.Valid(s.y[i])) continue;
        cv::circle(img, at(s.x[i], s.y[i]), 5, cv::Scalar(255, 255, 255), cv::FILLED, cv::LINE_AA);
        cv::circle(img, at(s.x[i], s.y[i]), 4, colour, cv::FILLED, cv::LINE_AA);
      }
    }
  }
  // Legend box in the corner of the plot area with the fewest data points under it.
  if (!series.empty()) {
    int label_w = 0;
    for (const Series& s : series) label_w = std::max(label_w, TextSize(s.label).width);
    const int row = text_h + 6;
    const cv::Size box(label_w + 50, static_cast<int>(series.size()) * row + 8);
    cv::Rect best;
    long fewest = -1;
    for (int corner = 0; corner < 4; ++corner) {
      const cv::Rect r(corner % 2 ? area.x + area.width - box.width - 8 : area.x + 8,
                       corner < 2 ? area.y + 8 : area.y + area.height - box.height - 8, box.width, box.height);
      long inside = 0;
      for (const Series& s : series)
        for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i)
          if (ax.Valid(s.x[i]) && ay.Valid(s.y[i]) && r.contains(pt(s.x[i], s.y[i]))) ++inside;
      if (fewest < 0 || inside < fewest) fewest = inside, best = r;
    }
    cv::rectangle(img, best, cv::Scalar(255, 255, 255), cv::FILLED);
    cv::rectangle(img, best, cv::Scalar(160, 160, 160), 1);
    for (size_t k = 0; k < series.size(); ++k) {
      const int y = best.y + 4 + static_cast<int>(k) * row + row / 2;
      const cv::Scalar colour = Bgr(series[k].rgb);
      cv::line(img, {best.x + 8, y}, {best.x + 36, y}, colour, 2, cv::LINE_AA);
      if (series[k].x.size() <= 30) cv::circle(img, {best.x + 22, y}, 4, colour, cv::FILLED, cv::LINE_AA);
      Text(&img, series[k].label, {best.x + 44, y + text_h / 2 - 3});
    }
  }
  // Title, x label centred under the axis, y label turned along the axis.
  Text(&img, title, {10, 24}, 0.55);
  if (!axes.x_label.empty()) {
    const cv::Size s = TextSize(axes.x_label);
    Text(&img, axes.x_label, {area.x + (area.width - s.width) / 2, H - 10});
  }
  if (!axes.y_label.empty()) {
    const cv::Size s = TextSize(axes.y_label);
    cv::Mat label(s.height + 2, s.width + 2, CV_8UC3, cv::Scalar(255, 255, 255));
    Text(&label, axes.y_label, {1, s.height - 4});
    cv::rotate(label, label, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int top = std::clamp(area.y + (area.height - label.rows) / 2, 0, std::max(0, H - label.rows));
    if (label.rows <= H) label.copyTo(img(cv::Rect(8, top, label.cols, label.rows)));
  }
  return img;
}

void WriteLinePlotPng(const std::string& path, const std::vector<Series>& series, const std::string& title,
                      const PlotAxes& axes) {
  WriteImagePng(path, DrawLinePlot(series, title, axes));
}

cv::Mat DrawHeatMap(const HeatMap& map) {
  const int cols = static_cast<int>(map.x_values.size()), rows = static_cast<int>(map.y_values.size());
  constexpr int kCellW = 150, kCellH = 72, kLeft = 110, kTop = 60, kBottom = 70;
  const int W = std::max({kLeft + cols * kCellW + 20, TextSize(map.title, 0.55).width + 20,
                          TextSize(map.note, 0.4).width + 20}),
            H = kTop + rows * kCellH + kBottom;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  auto colour = [](double ratio) {  // log2 ratio in [-2, 2] -> blue .. white .. red
    if (!std::isfinite(ratio) || ratio <= 0) return cv::Scalar(200, 200, 200);
    const double f = std::clamp(std::log2(ratio) / 2, -1.0, 1.0);
    const double keep = 255 * (1 - std::abs(f) * 0.8);
    return f < 0 ? cv::Scalar(255, keep, keep) : cv::Scalar(keep, keep, 255);  // BGR
  };
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const HeatMapCell& cell = map.cells[static_cast<size_t>(r)][static_cast<size_t>(c)];
      const cv::Rect box(kLeft + c * kCellW, kTop + (rows - 1 - r) * kCellH, kCellW, kCellH);
      cv::rectangle(img, box, colour(cell.estimate), cv::FILLED);
      const bool excludes_one = std::isfinite(cell.lo) && std::isfinite(cell.hi) && (cell.hi < 1 || cell.lo > 1);
      cv::rectangle(img, box, excludes_one ? cv::Scalar(0, 0, 0) : cv::Scalar(160, 160, 160), excludes_one ? 3 : 1);
      char line1[32] = "-", line2[48] = "";
      if (std::isfinite(cell.estimate)) std::snprintf(line1, sizeof line1, "%.2f", cell.estimate);
      if (std::isfinite(cell.lo) && std::isfinite(cell.hi)) {
        std::snprintf(line2, sizeof line2, "[%.2f, %.2f]", cell.lo, cell.hi);
      } else if (std::isfinite(cell.estimate)) {
        std::snprintf(line2, sizeof line2, "[unbounded]");
      }
      char line3[32] = "";
      if (cell.n > 0) std::snprintf(line3, sizeof line3, "n = %ld", cell.n);
      const cv::Size s1 = TextSize(line1, 0.6), s2 = TextSize(line2), s3 = TextSize(line3, 0.35);
      Text(&img, line1, {box.x + (kCellW - s1.width) / 2, box.y + 26}, 0.6);
      Text(&img, line2, {box.x + (kCellW - s2.width) / 2, box.y + 47});
      Text(&img, line3, {box.x + (kCellW - s3.width) / 2, box.y + 64}, 0.35, cv::Scalar(70, 70, 70));
    }
  }
  for (int c = 0; c < cols; ++c) {
    const cv::Size s = TextSize(map.x_values[static_cast<size_t>(c)]);
    Text(&img, map.x_values[static_cast<size_t>(c)], {kLeft + c * kCellW + (kCellW - s.width) / 2, kTop + rows * kCellH + 18});
  }
  for (int r = 0; r < rows; ++r) {
    const cv::Size s = TextSize(map.y_values[static_cast<size_t>(r)]);
    Text(&img, map.y_values[static_cast<size_t>(r)], {kLeft - 8 - s.width, kTop + (rows - 1 - r) * kCellH + kCellH / 2 + 5});
  }
  Text(&img, map.title, {10, 24}, 0.55);
  const cv::Size sx = TextSize(map.x_label);
  Text(&img, map.x_label, {kLeft + (cols * kCellW - sx.width) / 2, kTop + rows * kCellH + 40});
  Text(&img, map.y_label, {10, kTop - 10});
  if (!map.note.empty()) Text(&img, map.note, {10, H - 10}, 0.4, cv::Scalar(80, 80, 80));
  return img;
}

void WriteHeatMapPng(const std::string& path, const HeatMap& map) { WriteImagePng(path, DrawHeatMap(map)); }

}  // namespace semloc::harness
