#include "bench/harness/video.h"

#include <zlib.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

#include "bench/harness/plot.h"
#include "core/csv.h"
#include "core/output_files.h"
#include "core/error.h"
#include "core/occupancy_grid.h"

namespace semloc::harness {
namespace {

namespace fs = std::filesystem;

// The frame's layout: the map panel, the column right of it (inset, text, legend) and
// the error strip under both.
constexpr int kWidth = 1280, kHeight = 720, kPanelW = 900, kPanelH = 600, kStripH = kHeight - kPanelH;
constexpr int kInsetW = kWidth - kPanelW, kInsetH = kInsetW / 2;
constexpr char kMagic[8] = {'S', 'E', 'M', 'L', 'O', 'C', 'V', '1'};
constexpr int kSubpixel = 8;  // particle positions: panel pixels x 8, as int16

template <class T>
void Put(std::string* out, T v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof v);
}

int16_t Clamp16(double v) { return static_cast<int16_t>(std::clamp(std::lround(v), -32767L, 32767L)); }

// The world -> panel pixel map: px = ox + s x, py = oy - s y.
struct View {
  double ox = 0, oy = 0, s = 1;
  cv::Point2d operator()(double x, double y) const { return {ox + s * x, oy - s * y}; }
  cv::Point Px(double x, double y) const {
    const cv::Point2d p = (*this)(x, y);
    return {static_cast<int>(std::lround(std::clamp(p.x, -1e6, 1e6))),
            static_cast<int>(std::lround(std::clamp(p.y, -1e6, 1e6)))};
  }
};

View FitView(const FloorPlan& map) {
  double x0 = INFINITY, y0 = INFINITY, x1 = -INFINITY, y1 = -INFINITY;
  auto grow = [&](double x, double y) { x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x), y1 = std::max(y1, y); };
  if (map.grid) {
    const OccupancyGrid& g = *map.grid;
    for (int cx : {0, g.width})
      for (int cy : {0, g.height}) {
        const Eigen::Vector2d c = g.CellCentre(cx, cy);
        grow(c.x(), c.y());
      }
  }
  for (const Wall& w : map.walls)
    for (const auto& p : w.points) grow(p.x(), p.y());
  for (const MapObject& o : map.objects) grow(o.x, o.y);
  if (!std::isfinite(x0)) x0 = y0 = 0, x1 = y1 = 1;
  constexpr int margin = 16;
  View v;
  v.s = std::min((kPanelW - 2 * margin) / std::max(x1 - x0, 1e-3), (kPanelH - 2 * margin) / std::max(y1 - y0, 1e-3));
  v.ox = margin + (kPanelW - 2 * margin - (x1 - x0) * v.s) / 2 - x0 * v.s;
  v.oy = margin + (kPanelH - 2 * margin - (y1 - y0) * v.s) / 2 + y1 * v.s;
  return v;
}

cv::Mat DrawBackground(const FloorPlan& map, const View& v) {
  cv::Mat img(kPanelH, kPanelW, CV_8UC3, cv::Scalar(255, 255, 255));
  if (map.grid) {
    const OccupancyGrid& g = *map.grid;
    img.setTo(cv::Scalar(215, 215, 215));
    for (int py = 0; py < kPanelH; ++py)
      for (int px = 0; px < kPanelW; ++px) {
        int cx = 0, cy = 0;
        if (g.CellOf((px - v.ox) / v.s, (v.oy - py) / v.s, &cx, &cy) && g.at(cx, cy) == OccupancyGrid::kFree)
          img.at<cv::Vec3b>(py, px) = cv::Vec3b(255, 255, 255);
      }
    for (int cy = 0; cy < g.height; ++cy)  // every occupied cell, however small the scale
      for (int cx = 0; cx < g.width; ++cx)
        if (g.at(cx, cy) == OccupancyGrid::kOccupied) {
          const Eigen::Vector2d c = g.CellCentre(cx, cy);
          const cv::Point p = v.Px(c.x(), c.y());
          if (p.inside(cv::Rect(0, 0, kPanelW, kPanelH))) img.at<cv::Vec3b>(p) = cv::Vec3b(40, 40, 40);
        }
  }
  DrawFloorPlan(&img, map, [&](const Eigen::Vector2d& p) { return v.Px(p.x(), p.y()); }, 2);
  return img;
}

// A zlib stream read piece by piece, every read checked against the end.
class Reader {
 public:
  Reader(const std::string& data, size_t offset, std::string path) : path_(std::move(path)) {
    std::memset(&z_, 0, sizeof z_);
    if (inflateInit(&z_) != Z_OK) throw std::runtime_error("inflateInit failed");
    z_.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data() + offset));
    z_.avail_in = static_cast<uInt>(data.size() - offset);
  }
  ~Reader() { inflateEnd(&z_); }
  void Bytes(void* out, size_t n, const char* what) {
    z_.next_out = static_cast<Bytef*>(out);
    z_.avail_out = static_cast<uInt>(n);
    while (z_.avail_out > 0) {
      const int rc = inflate(&z_, Z_NO_FLUSH);
      if ((rc == Z_STREAM_END && z_.avail_out > 0) || (rc == Z_BUF_ERROR && z_.avail_in == 0)) {
        Fail(std::string("ends inside ") + what + " (truncated)");
      }
      if (rc != Z_OK && rc != Z_STREAM_END) Fail(std::string("is corrupt (zlib) at ") + what);
    }
  }
  template <class T>
  T Get(const char* what) {
    T v;
    Bytes(&v, sizeof v, what);
    return v;
  }
  std::string String(size_t n, const char* what) {
    std::string s(n, '\0');
    if (n) Bytes(s.data(), n, what);
    return s;
  }
  [[noreturn]] void Fail(const std::string& why) const {
    throw InputError(path_, 0, why + " (a run's particles.bin, written by semloc run --dump-particles)");
  }

 private:
  z_stream z_;
  std::string path_;
};

struct Frame {
  double t = 0;
  float truth[3] = {}, estimate[3] = {}, cov[3] = {};
  bool localized = false;
  float error = 0, mode_mass = 0;
  std::vector<std::array<int16_t, 2>> particles;
  std::vector<uint8_t> weights;
  std::vector<std::pair<std::string, float>> bearings;
  std::vector<std::array<int16_t, 2>> scan;  // cm, robot frame
  std::string inset_jpeg;
};

// false at the end mark.
bool ReadFrame(Reader* r, Frame* f) {
  const uint8_t tag = r->Get<uint8_t>("a frame's tag");
  if (tag == 0) return false;
  if (tag != 1) r->Fail("has an unknown frame tag " + std::to_string(tag));
  f->t = r->Get<double>("a frame's time");
  r->Bytes(f->truth, sizeof f->truth, "the truth");
  r->Bytes(f->estimate, sizeof f->estimate, "the estimate");
  r->Bytes(f->cov, sizeof f->cov, "the covariance");
  f->localized = r->Get<uint8_t>("localized") != 0;
  f->error = r->Get<float>("the error");
  f->mode_mass = r->Get<float>("the mode mass");
  const uint32_t np = r->Get<uint32_t>("the particle count");
  if (np > 10'000'000) r->Fail("holds a frame of " + std::to_string(np) + " particles (at most 10^7)");
  f->particles.resize(np);
  f->weights.resize(np);
  if (np) {
    r->Bytes(f->particles.data(), np * sizeof f->particles[0], "the particles");
    r->Bytes(f->weights.data(), np, "the weights");
  }
  const uint16_t nb = r->Get<uint16_t>("the bearing count");
  f->bearings.clear();
  for (int i = 0; i < nb; ++i) {
    const uint8_t len = r->Get<uint8_t>("a class name's length");
    std::string name = r->String(len, "a class name");
    f->bearings.emplace_back(std::move(name), r->Get<float>("a bearing"));
  }
  const uint16_t ns = r->Get<uint16_t>("the scan's size");
  f->scan.resize(ns);
  if (ns) r->Bytes(f->scan.data(), ns * sizeof f->scan[0], "the scan");
  const uint32_t nj = r->Get<uint32_t>("the inset's size");
  if (nj > (64u << 20)) r->Fail("holds an inset of " + std::to_string(nj) + " bytes (at most 64 MiB)");
  f->inset_jpeg = r->String(nj, "the inset");
  return true;
}

cv::Scalar Rgb(const std::array<int, 3>& c) { return cv::Scalar(c[2], c[1], c[0]); }

}  // namespace

struct VideoRecorder::State {
  std::string title;
  View view;
  cv::Mat background;
  VideoOptions options;
  double last_t = -INFINITY;
  long frames = 0;
  z_stream z{};
  bool open = false;
  std::string compressed;  // kMagic, then the zlib stream
  std::string pending;     // bytes not yet given to deflate

  void Flush(int mode) {
    z.next_in = reinterpret_cast<Bytef*>(pending.data());
    z.avail_in = static_cast<uInt>(pending.size());
    char buf[1 << 16];
    int rc;
    do {
      z.next_out = reinterpret_cast<Bytef*>(buf);
      z.avail_out = sizeof buf;
      rc = deflate(&z, mode);
      compressed.append(buf, sizeof buf - z.avail_out);
    } while (z.avail_out == 0 || (mode == Z_FINISH && rc != Z_STREAM_END));
    pending.clear();
  }
  void Finish() {
    if (!open) return;
    Put<uint8_t>(&pending, 0);
    Flush(Z_FINISH);
    deflateEnd(&z);
    open = false;
  }
};

VideoRecorder::VideoRecorder() : s_(std::make_unique<State>()) {}
VideoRecorder::~VideoRecorder() {
  if (s_ && s_->open) deflateEnd(&s_->z);
}
VideoRecorder::VideoRecorder(VideoRecorder&&) noexcept = default;

VideoRecorder::VideoRecorder(const FloorPlan& map, const VideoOptions& options, const std::string& title)
    : s_(std::make_unique<State>()) {
  if (!(options.fps > 0) || !(options.duration_s >= 0) || options.particles < 0) {
    throw InputError("<command line>", 0, "--video-fps > 0, --video-duration >= 0 and --dump-particles >= 0 expected");
  }
  State& s = *s_;
  s.title = title;
  s.options = options;
  s.view = FitView(map);
  s.background = DrawBackground(map, s.view);
  if (deflateInit(&s.z, 3) != Z_OK) throw std::runtime_error("deflateInit failed");
  s.open = true;
  s.compressed.assign(kMagic, sizeof kMagic);
  Put<uint32_t>(&s.pending, static_cast<uint32_t>(title.size()));
  s.pending += title;
  Put(&s.pending, s.view.ox), Put(&s.pending, s.view.oy), Put(&s.pending, s.view.s);
  std::vector<uchar> png;
  cv::imencode(".png", s.background, png);
  Put<uint32_t>(&s.pending, static_cast<uint32_t>(png.size()));
  s.pending.append(reinterpret_cast<const char*>(png.data()), png.size());
}

long VideoRecorder::frames() const { return s_->frames; }

void VideoRecorder::Add(const VideoFrameData& f) {
  State& s = *s_;
  if (!s.open) throw std::logic_error("VideoRecorder::Add after the recording was written");
  if (f.t < s.last_t + 1 / s.options.fps - 1e-9) return;
  s.last_t = f.t;
  ++s.frames;
  std::string& p = s.pending;
  Put<uint8_t>(&p, 1);
  Put(&p, f.t);
  for (double v : {f.truth.x(), f.truth.y(), f.truth.z()}) Put(&p, static_cast<float>(v));
  for (double v : {f.estimate.x(), f.estimate.y(), f.estimate.z()}) Put(&p, static_cast<float>(v));
  for (double v : {f.covariance(0, 0), f.covariance(0, 1), f.covariance(1, 1)}) Put(&p, static_cast<float>(v));
  Put<uint8_t>(&p, f.localized ? 1 : 0);
  Put(&p, static_cast<float>(f.error_m));
  Put(&p, static_cast<float>(f.mode_mass));
  // Every k-th particle, positions in panel pixels, weights relative to the heaviest.
  const size_t n = f.particles.size(), keep = static_cast<size_t>(s.options.particles);
  const size_t stride = keep == 0 ? 0 : (n + keep - 1) / keep;
  float wmax = 0;
  for (const auto& q : f.particles) wmax = std::max(wmax, q[2]);
  std::string xy, w;
  for (size_t i = 0; stride && i < n; i += stride) {
    const cv::Point2d px = s.view(f.particles[i][0], f.particles[i][1]);
    Put(&xy, Clamp16(px.x * kSubpixel));
    Put(&xy, Clamp16(px.y * kSubpixel));
    w += static_cast<char>(wmax > 0 ? static_cast<uint8_t>(std::lround(255.0 * f.particles[i][2] / wmax)) : 0);
  }
  Put<uint32_t>(&p, static_cast<uint32_t>(w.size()));
  p += xy;
  p += w;
  const size_t nb = std::min<size_t>(f.bearings.size(), 65535);
  Put<uint16_t>(&p, static_cast<uint16_t>(nb));
  for (size_t i = 0; i < nb; ++i) {
    const std::string name = f.bearings[i].first.substr(0, 255);
    Put<uint8_t>(&p, static_cast<uint8_t>(name.size()));
    p += name;
    Put(&p, f.bearings[i].second);
  }
  const size_t scan_stride = f.scan.size() > 720 ? (f.scan.size() + 719) / 720 : 1;
  std::string scan;
  uint16_t ns = 0;
  for (size_t i = 0; i < f.scan.size(); i += scan_stride, ++ns) {
    Put(&scan, Clamp16(f.scan[i].x() * 100));
    Put(&scan, Clamp16(f.scan[i].y() * 100));
  }
  Put(&p, ns);
  p += scan;
  std::vector<uchar> jpeg;
  if (f.camera && !f.camera->image.empty()) {
    cv::Mat inset;
    cv::resize(DrawDetections(*f.camera), inset, cv::Size(kInsetW, kInsetH), 0, 0, cv::INTER_AREA);
    cv::imencode(".jpg", inset, jpeg, {cv::IMWRITE_JPEG_QUALITY, 80});
  }
  Put<uint32_t>(&p, static_cast<uint32_t>(jpeg.size()));
  p.append(reinterpret_cast<const char*>(jpeg.data()), jpeg.size());
  if (p.size() > (1 << 20)) s.Flush(Z_NO_FLUSH);
}

void VideoRecorder::WriteDump(const std::string& path) const {
  s_->Finish();
  WriteFileAtomically(path, s_->compressed);
}

VideoRecorder ReadVideoDump(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, 0, "cannot read (write it with semloc run --dump-particles)");
  VideoRecorder rec;
  VideoRecorder::State& s = *rec.s_;
  s.compressed.assign(std::istreambuf_iterator<char>(f), {});
  if (s.compressed.size() < sizeof kMagic || std::memcmp(s.compressed.data(), kMagic, sizeof kMagic) != 0) {
    throw InputError(path, 0, "is not a semloc particle dump (no SEMLOCV1 header)");
  }
  Reader r(s.compressed, sizeof kMagic, path);
  const uint32_t title_len = r.Get<uint32_t>("the title's length");
  if (title_len > 4096) r.Fail("has a title of " + std::to_string(title_len) + " bytes");
  s.title = r.String(title_len, "the title");
  s.view.ox = r.Get<double>("the view"), s.view.oy = r.Get<double>("the view"), s.view.s = r.Get<double>("the view");
  const uint32_t png_len = r.Get<uint32_t>("the map's size");
  if (png_len > (64u << 20)) r.Fail("has a map image of " + std::to_string(png_len) + " bytes");
  const std::string png = r.String(png_len, "the map image");
  s.background = cv::imdecode(std::vector<uchar>(png.begin(), png.end()), cv::IMREAD_COLOR);
  if (s.background.size() != cv::Size(kPanelW, kPanelH)) r.Fail("has a map image that does not decode to 900x600");
  Frame fr;
  while (ReadFrame(&r, &fr)) ++s.frames;
  return rec;
}

double VideoRecorder::Render(const std::string& path, const VideoOptions& options) const {
  const auto start = std::chrono::steady_clock::now();
  State& s = *s_;
  s.Finish();
  const std::string where = "the particle dump";
  // Pass 1: the error strip and every frame's time.
  std::vector<double> t, err;
  std::vector<bool> localized;
  {
    Reader r(s.compressed, sizeof kMagic, where);
    const uint32_t title_len = r.Get<uint32_t>("title");
    r.String(title_len, "title");
    for (int i = 0; i < 3; ++i) r.Get<double>("view");
    r.String(r.Get<uint32_t>("map"), "map");
    Frame f;
    while (ReadFrame(&r, &f)) t.push_back(f.t), err.push_back(f.error), localized.push_back(f.localized);
  }
  if (t.empty()) throw InputError(path, 0, "the run has no frames to show");
  const double span = t.back() - t.front();
  const double speed = options.duration_s > 0 && span > 0 ? span / options.duration_s : 1.0;
  // The strip: the error over the run (lost frames shaded), drawn once.
  cv::Mat strip(kStripH, kWidth, CV_8UC3, cv::Scalar(255, 255, 255));
  constexpr int sl = 70, sr = 20, st = 12, sb = 26;
  double elo = 0, ehi = *std::max_element(err.begin(), err.end());
  const std::vector<double> ticks = NiceTicks(&elo, &ehi, 3);
  auto sx = [&](double tt) { return sl + (span > 0 ? (tt - t.front()) / span : 0) * (kWidth - sl - sr); };
  auto sy = [&](double e) { return kStripH - sb - (e - elo) / (ehi - elo) * (kStripH - st - sb); };
  for (size_t i = 0; i + 1 < t.size(); ++i)
    if (!localized[i])
      cv::rectangle(strip, cv::Point(static_cast<int>(sx(t[i])), st), cv::Point(static_cast<int>(sx(t[i + 1])), kStripH - sb),
                    cv::Scalar(215, 215, 250), cv::FILLED);
  for (double v : ticks) {
    const int y = static_cast<int>(std::lround(sy(v)));
    cv::line(strip, {sl, y}, {kWidth - sr, y}, cv::Scalar(225, 225, 225), 1);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    cv::putText(strip, buf, {sl - 8 - 8 * static_cast<int>(std::strlen(buf)), y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  std::vector<cv::Point> line;
  for (size_t i = 0; i < t.size(); ++i) line.emplace_back(static_cast<int>(sx(t[i])), static_cast<int>(sy(std::min(err[i], ehi))));
  cv::polylines(strip, line, false, Rgb(PaletteColour(1)), 1, cv::LINE_AA);
  cv::rectangle(strip, cv::Point(sl, st), cv::Point(kWidth - sr, kStripH - sb), cv::Scalar(90, 90, 90), 1);
  cv::putText(strip, "position error (m); shaded: not localized", {sl, kStripH - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.42,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  char span_text[64];
  std::snprintf(span_text, sizeof span_text, "%.0f s", span);
  cv::putText(strip, span_text, {kWidth - sr - 40, kStripH - 8}, cv::FONT_HERSHEY_SIMPLEX, 0.42, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  // The colours of the particles by weight (viridis, light to heavy).
  cv::Mat ramp(1, 256, CV_8UC1), lut;
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(i) = static_cast<uchar>(i);
  cv::applyColorMap(ramp, lut, cv::COLORMAP_VIRIDIS);
  // The writer, via a temporary name that keeps the container's extension.
  StagedFile file(path);
  const fs::path tmp(file.path());
  cv::VideoWriter writer;
  const bool still = options.still_s >= 0;
  if (still && options.still_s > t.back()) {
    throw InputError(path, 0, "--still: the run's recorded frames end at " + std::to_string(t.back()) + " s");
  }
  for (const char* cc : {"avc1", "mp4v"}) {
    if (still) break;
    writer.open(tmp.string(), cv::VideoWriter::fourcc(cc[0], cc[1], cc[2], cc[3]), options.fps, cv::Size(kWidth, kHeight));
    if (writer.isOpened()) break;
  }
  if (!still && !writer.isOpened()) throw InputError(path, 0, "cannot open an MP4 writer (OpenCV's FFmpeg backend)");
  // Pass 2: each recorded frame drawn once and written as often as the output frames
  // that fall on it (from its time to the next one's, at `speed`).
  Reader r(s.compressed, sizeof kMagic, where);
  r.String(r.Get<uint32_t>("title"), "title");
  for (int i = 0; i < 3; ++i) r.Get<double>("view");
  r.String(r.Get<uint32_t>("map"), "map");
  const View& v = s.view;
  cv::Mat frame(kHeight, kWidth, CV_8UC3);
  std::vector<cv::Point> trail;
  long written = 0;
  Frame f;
  std::vector<size_t> order;
  for (size_t i = 0; ReadFrame(&r, &f); ++i) {
    const double next = i + 1 < t.size() ? t[i + 1] : t[i] + speed / options.fps;
    const long until = static_cast<long>(std::ceil((next - t.front()) / speed * options.fps - 1e-9));
    trail.push_back(v.Px(f.truth[0], f.truth[1]));
    if (still ? f.t < options.still_s : until <= written) continue;
    frame.setTo(cv::Scalar(255, 255, 255));
    s.background.copyTo(frame(cv::Rect(0, 0, kPanelW, kPanelH)));
    cv::Mat panel = frame(cv::Rect(0, 0, kPanelW, kPanelH));
    // The cloud, light particles first.
    order.resize(f.weights.size());
    for (size_t k = 0; k < order.size(); ++k) order[k] = k;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return f.weights[a] < f.weights[b]; });
    for (size_t k : order) {
      const cv::Point p(f.particles[k][0] / kSubpixel, f.particles[k][1] / kSubpixel);
      const cv::Vec3b c = lut.at<cv::Vec3b>(f.weights[k]);
      cv::rectangle(panel, p - cv::Point(1, 1), p + cv::Point(1, 1), cv::Scalar(c[0], c[1], c[2]), cv::FILLED);
    }
    // The truth's last 10 s and now.
    const size_t tail = static_cast<size_t>(std::max(1.0, 10 * options.fps));
    for (size_t k = trail.size() - std::min(trail.size(), tail) + 1; k < trail.size(); ++k) {
      const cv::Point d = trail[k] - trail[k - 1];
      if (d.dot(d) <= v.s * v.s) cv::line(panel, trail[k - 1], trail[k], Rgb(PaletteColour(0)), 1, cv::LINE_AA);  // not across a kidnap
    }
    const cv::Point est = v.Px(f.estimate[0], f.estimate[1]);
    const double yaw = f.estimate[2];
    // Bearings as rays from the estimate (class colours), the scan at the estimate.
    for (const auto& [name, b] : f.bearings) {
      const double a = yaw + b;
      const cv::Point end = v.Px(f.estimate[0] + 8 * std::cos(a), f.estimate[1] + 8 * std::sin(a));
      cv::line(panel, est, end, ClassColour(name), 1, cv::LINE_AA);
    }
    for (const auto& q : f.scan) {
      const double lx = q[0] / 100.0, ly = q[1] / 100.0;
      const cv::Point p = v.Px(f.estimate[0] + std::cos(yaw) * lx - std::sin(yaw) * ly,
                               f.estimate[1] + std::sin(yaw) * lx + std::cos(yaw) * ly);
      cv::rectangle(panel, p - cv::Point(1, 1), p + cv::Point(1, 1), Rgb(PaletteColour(2)), cv::FILLED);
    }
    const cv::Point truth = v.Px(f.truth[0], f.truth[1]);
    cv::circle(panel, truth, 6, Rgb(PaletteColour(0)), 2, cv::LINE_AA);
    cv::line(panel, truth, truth + cv::Point(static_cast<int>(14 * std::cos(f.truth[2])), static_cast<int>(-14 * std::sin(f.truth[2]))),
             Rgb(PaletteColour(0)), 2, cv::LINE_AA);
    // The estimate with its 2-sigma ellipse; grey when the filter is not localized.
    const cv::Scalar ec = f.localized ? Rgb(PaletteColour(1)) : cv::Scalar(130, 130, 130);
    Eigen::Matrix2d cov;
    cov << f.cov[0], f.cov[1], f.cov[1], f.cov[2];
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    if (eig.info() == Eigen::Success && eig.eigenvalues().minCoeff() >= 0) {
      const Eigen::Vector2d major = eig.eigenvectors().col(1);
      const double angle = -std::atan2(major.y(), major.x()) * 180 / M_PI;
      const cv::Size axes(static_cast<int>(std::lround(std::min(2e3, 2 * std::sqrt(eig.eigenvalues()(1)) * v.s))),
                          static_cast<int>(std::lround(std::min(2e3, 2 * std::sqrt(eig.eigenvalues()(0)) * v.s))));
      cv::ellipse(panel, est, axes, angle, 0, 360, ec, 2, cv::LINE_AA);
    }
    cv::circle(panel, est, 7, ec, 2, cv::LINE_AA);  // a ring: the cloud under it stays visible
    cv::line(panel, est, est + cv::Point(static_cast<int>(16 * std::cos(yaw)), static_cast<int>(-16 * std::sin(yaw))), ec, 2,
             cv::LINE_AA);
    cv::rectangle(frame, cv::Rect(0, 0, kPanelW, kPanelH), cv::Scalar(160, 160, 160), 1);
    // The right column: the camera frame, the numbers, the legend.
    int y = 24;
    if (!f.inset_jpeg.empty()) {
      const cv::Mat inset = cv::imdecode(std::vector<uchar>(f.inset_jpeg.begin(), f.inset_jpeg.end()), cv::IMREAD_COLOR);
      if (inset.size() == cv::Size(kInsetW, kInsetH)) inset.copyTo(frame(cv::Rect(kPanelW, 0, kInsetW, kInsetH)));
      y = kInsetH + 24;
    }
    auto text = [&](const std::string& str, const cv::Scalar& c = cv::Scalar(0, 0, 0), double scale = 0.5) {
      cv::putText(frame, str, {kPanelW + 14, y}, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
      y += 24;
    };
    char buf[128];
    text(s.title, cv::Scalar(0, 0, 0), 0.55);
    std::snprintf(buf, sizeof buf, "t = %.1f s   (x%.2g)", f.t, speed);
    text(buf);
    std::snprintf(buf, sizeof buf, "position error %.2f m", f.error);
    text(buf);
    std::snprintf(buf, sizeof buf, "%s, mode holds %.0f %%", f.localized ? "localized" : "NOT localized", 100 * f.mode_mass);
    text(buf, f.localized ? cv::Scalar(0, 0, 0) : cv::Scalar(0, 0, 200));
    std::snprintf(buf, sizeof buf, "%zu bearings, %zu beams, %zu particles shown", f.bearings.size(), f.scan.size(),
                  f.particles.size());
    text(buf, cv::Scalar(0, 0, 0), 0.42);
    y += 8;
    auto legend = [&](const cv::Scalar& c, const std::string& str, int kind) {
      const cv::Point p(kPanelW + 24, y - 5);
      if (kind == 0) cv::circle(frame, p, 6, c, 2, cv::LINE_AA);
      if (kind == 1) cv::circle(frame, p, 7, c, 2, cv::LINE_AA);
      if (kind == 2) cv::line(frame, p - cv::Point(10, 0), p + cv::Point(10, 0), c, 1, cv::LINE_AA);
      cv::putText(frame, str, {kPanelW + 44, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      y += 22;
    };
    legend(Rgb(PaletteColour(0)), "truth (trail: last 10 s)", 0);
    legend(Rgb(PaletteColour(1)), "estimate, 2-sigma ellipse", 1);
    legend(ClassColour("door"), "bearing rays, by class", 2);
    legend(Rgb(PaletteColour(2)), "laser scan at the estimate", 2);
    for (int k = 0; k < 120; ++k) {
      const cv::Vec3b c = lut.at<cv::Vec3b>(k * 255 / 119);
      cv::line(frame, {kPanelW + 14 + k, y - 10}, {kPanelW + 14 + k, y}, cv::Scalar(c[0], c[1], c[2]), 1);
    }
    cv::putText(frame, "particle weight", {kPanelW + 144, y}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                cv::LINE_AA);
    // The strip with its cursor.
    strip.copyTo(frame(cv::Rect(0, kPanelH, kWidth, kStripH)));
    const int cx = static_cast<int>(sx(f.t));
    cv::line(frame, {cx, kPanelH + st}, {cx, kHeight - sb}, cv::Scalar(0, 0, 0), 2);
    if (still) {
      WriteImagePng(path, frame);
      return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    for (; written < until; ++written) writer.write(frame);
  }
  writer.release();
  file.Commit();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace semloc::harness
