#include "sim/sensors/renderer.h"

#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>

#include "core/angles.h"

namespace semloc::sim {
namespace {

uint32_t Mix(uint32_t h) {  // a 32-bit finaliser (MurmurHash3 fmix32)
  h ^= h >> 16;
  h *= 0x85ebca6bu;
  h ^= h >> 13;
  h *= 0xc2b2ae35u;
  h ^= h >> 16;
  return h;
}

uint32_t HashCell(uint32_t seed, int64_t ix, int64_t iy) {
  return Mix(seed ^ Mix(static_cast<uint32_t>(ix) * 0x9e3779b1u + Mix(static_cast<uint32_t>(iy) + 0x7f4a7c15u)));
}

uint32_t HashString(const std::string& s) {  // FNV-1a
  uint32_t h = 2166136261u;
  for (unsigned char c : s) h = (h ^ c) * 16777619u;
  return h;
}

float Unit(uint32_t h) { return static_cast<float>(h >> 8) * (1.0f / 16777216.0f); }  // [0, 1)

constexpr double kCell[3] = {0.30, 0.11, 0.04};  // texture octaves, metres
constexpr float kWeight[3] = {0.5f, 0.3f, 0.2f};

struct Crossing {
  double t = 0;       // horizontal distance where the ray enters
  double t_exit = 0;  // boxes: where it leaves the footprint
  bool box = false;
  int index = 0;      // wall segment or box
  int face = -1;      // box side entered (-1: camera inside the footprint)
  double s = 0;       // coordinate along the entered wall or face, metres
  double incidence = 1;  // |cos| of the angle between the ray and the face normal
};

constexpr double kLightX = 0.6, kLightY = 0.8;  // a fixed horizontal light direction

}  // namespace

// Texture in [-1, 1] at surface coordinates (a, b) metres, for a pixel that covers
// `footprint` metres of the surface.
float EquirectRenderer::Texture(const Surface& sf, double a, double b, double footprint) {
  float v = 0;
  for (int o = 0; o < 3; ++o) {
    const double ratio = kCell[o] / footprint;  // pixels per cell
    if (ratio < 1.5) break;                     // finer octaves are smaller still
    const float fade = static_cast<float>(std::min(1.0, (ratio - 1.5) / 1.5));
    const auto ix = static_cast<int64_t>(std::floor(a * (1 / kCell[o]) + sf.offset_a[o]));
    const auto iy = static_cast<int64_t>(std::floor(b * (1 / kCell[o]) + sf.offset_b[o]));
    v += kWeight[o] * fade * (2 * Unit(HashCell(sf.octave_seed[o], ix, iy)) - 1);
  }
  return v;
}

int EquirectRenderer::AddSurface(int owner, uint32_t seed, const float bgr[3], float light) {
  Surface s;
  s.owner = owner;
  for (int o = 0; o < 3; ++o) {
    s.octave_seed[o] = seed + 0x632be5abu * static_cast<uint32_t>(o + 1);
    // Per-octave offsets so cell edges of different octaves do not line up.
    s.offset_a[o] = Unit(Mix(s.octave_seed[o] ^ 0x1234567u));
    s.offset_b[o] = Unit(Mix(s.octave_seed[o] ^ 0x7654321u));
  }
  s.b = bgr[0];
  s.g = bgr[1];
  s.r = bgr[2];
  s.light = light;
  surfaces_.push_back(s);
  return static_cast<int>(surfaces_.size()) - 1;
}

EquirectRenderer::EquirectRenderer(const FloorPlan& plan, const ImageSpec& spec, uint64_t run_seed)
    : spec_(spec), seed_(Mix(static_cast<uint32_t>(run_seed) ^ Mix(static_cast<uint32_t>(run_seed >> 32) + 17))) {
  double max_wall = 0;
  for (const Wall& w : plan.walls) max_wall = std::max(max_wall, w.height_m);
  ceiling_m_ = spec.ceiling_height_m > 0 ? spec.ceiling_height_m : (max_wall > 0 ? max_wall : 3.0);

  uint32_t n = 0;
  auto next_seed = [&] { return Mix(seed_ + 0x9e3779b9u * ++n); };
  for (const Wall& w : plan.walls) {
    for (size_t i = 0; i + 1 < w.points.size(); ++i) {
      const uint32_t sd = next_seed();
      const float tint = 0.08f * (Unit(Mix(sd)) - 0.5f);
      const float colour[3] = {0.78f + tint, 0.84f + tint, 0.88f + tint};
      const Eigen::Vector2d e = (w.points[i + 1] - w.points[i]).normalized();
      const float light = static_cast<float>(0.75 + 0.25 * std::abs(-e.y() * kLightX + e.x() * kLightY));
      walls_.push_back({w.points[i], w.points[i + 1], 0.0, w.height_m, AddSurface(kWall, sd, colour, light)});
    }
  }
  for (size_t k = 0; k < plan.objects.size(); ++k) {
    const MapObject& o = plan.objects[k];
    const uint32_t cls = HashString(o.class_name);
    float colour[3];
    for (int c = 0; c < 3; ++c) {
      colour[c] = 0.3f + 0.6f * Unit(Mix(cls + 0x51ed27u * static_cast<uint32_t>(c + 1)));
    }
    Box b;
    b.centre = {o.x, o.y};
    b.c = std::cos(o.yaw);
    b.s = std::sin(o.yaw);
    b.hx = o.size.x() / 2;
    b.hy = o.size.y() / 2;
    b.z0 = o.z;
    b.z1 = std::min(o.z + o.size.z(), ceiling_m_);
    const int owner = static_cast<int>(k);
    // Outward normals of the -x, +x, -y, +y faces in the map frame.
    const Eigen::Vector2d normals[4] = {{-b.c, -b.s}, {b.c, b.s}, {b.s, -b.c}, {-b.s, b.c}};
    for (int f = 0; f < 4; ++f) {
      const float light = static_cast<float>(0.65 + 0.35 * std::max(0.0, normals[f].x() * kLightX + normals[f].y() * kLightY));
      b.side_surface[f] = AddSurface(owner, next_seed(), colour, light);
    }
    b.top_surface = AddSurface(owner, next_seed(), colour, 1.0f);
    b.bottom_surface = AddSurface(owner, next_seed(), colour, 0.5f);
    boxes_.push_back(b);
  }
  const float floor_colour[3] = {0.42f, 0.48f, 0.55f};
  const float ceiling_colour[3] = {0.93f, 0.93f, 0.93f};
  floor_surface_ = AddSurface(kFloor, next_seed(), floor_colour, 0.85f);
  ceiling_surface_ = AddSurface(kCeiling, next_seed(), ceiling_colour, 1.0f);

  const EquirectCamera cam = camera();
  tan_elev_.resize(spec_.height);
  cos_elev_.resize(spec_.height);
  for (int v = 0; v < spec_.height; ++v) {
    const double e = cam.ElevationFromV(v + 0.5);
    tan_elev_[v] = std::tan(e);
    cos_elev_[v] = std::cos(e);
  }
}

void EquirectRenderer::Render(const Eigen::Vector3d& position, double yaw, int64_t frame_index, cv::Mat* bgr,
                              cv::Mat* owner) const {
  const int W = spec_.width, H = spec_.height;
  const EquirectCamera cam = camera();
  const double zc = std::clamp(position.z(), 1e-3, ceiling_m_ - 1e-3);
  const Eigen::Vector2d o = position.head<2>();
  const double pixel_rad = kPi / H;
  // Rendered column-major (row i of the transposed image is column i), then transposed.
  cv::Mat colour_t(W, H, CV_8UC3);
  cv::Mat owner_t;
  if (owner) owner_t.create(W, H, CV_32S);
  std::vector<Crossing> crossings;
  std::vector<uint8_t> filled(H);

  // Row range [first, last] whose centre elevation lies in [e_lo, e_hi].
  auto rows = [&](double e_lo, double e_hi, int* first, int* last) {
    *first = std::max(0, static_cast<int>(std::ceil(H * (kPi / 2 - e_hi) / kPi - 0.5)));
    *last = std::min(H - 1, static_cast<int>(std::floor(H * (kPi / 2 - e_lo) / kPi - 0.5)));
  };

  for (int i = 0; i < W; ++i) {
    const double phi = yaw + cam.BearingFromU(i + 0.5);
    const Eigen::Vector2d d(std::cos(phi), std::sin(phi));
    crossings.clear();
    for (size_t k = 0; k < walls_.size(); ++k) {
      const Segment& sg = walls_[k];
      const Eigen::Vector2d e = sg.b - sg.a, w = sg.a - o;
      const double denom = d.x() * e.y() - d.y() * e.x();
      if (std::abs(denom) < 1e-12) continue;
      const double t = (w.x() * e.y() - w.y() * e.x()) / denom;
      const double s = (w.x() * d.y() - w.y() * d.x()) / denom;
      if (t <= 1e-6 || s < 0 || s > 1) continue;
      const double len = e.norm();
      Crossing c;
      c.t = c.t_exit = t;
      c.index = static_cast<int>(k);
      c.s = s * len;
      c.incidence = std::abs(denom) / len;
      crossings.push_back(c);
    }
    for (size_t k = 0; k < boxes_.size(); ++k) {
      const Box& b = boxes_[k];
      const Eigen::Vector2d rel = o - b.centre;
      const double lox = b.c * rel.x() + b.s * rel.y(), loy = -b.s * rel.x() + b.c * rel.y();
      const double ldx = b.c * d.x() + b.s * d.y(), ldy = -b.s * d.x() + b.c * d.y();
      double t_near = -INFINITY, t_far = INFINITY;
      int face = -1;
      auto slab = [&](double lo, double ld, double h, int minus_face) {
        if (std::abs(ld) < 1e-12) return std::abs(lo) <= h;
        double t1 = (-h - lo) / ld, t2 = (h - lo) / ld;
        int f = minus_face;
        if (t1 > t2) {
          std::swap(t1, t2);
          f = minus_face + 1;
        }
        if (t1 > t_near) {
          t_near = t1;
          face = f;
        }
        t_far = std::min(t_far, t2);
        return true;
      };
      if (!slab(lox, ldx, b.hx, 0) || !slab(loy, ldy, b.hy, 2)) continue;
      if (t_far < std::max(t_near, 0.0)) continue;
      Crossing c;
      c.box = true;
      c.index = static_cast<int>(k);
      c.t_exit = t_far;
      if (t_near < 0) {
        c.t = 0;
        c.face = -1;
      } else {
        c.t = t_near;
        c.face = face;
        const double px = lox + t_near * ldx, py = loy + t_near * ldy;
        c.s = face < 2 ? py + b.hy : px + b.hx;
        c.incidence = std::abs(face < 2 ? ldx : ldy);
      }
      crossings.push_back(c);
    }
    std::sort(crossings.begin(), crossings.end(), [](const Crossing& a, const Crossing& b) { return a.t < b.t; });

    cv::Vec3b* out = colour_t.ptr<cv::Vec3b>(i);
    int32_t* own = owner ? owner_t.ptr<int32_t>(i) : nullptr;
    std::fill(filled.begin(), filled.end(), 0);
    int left = H;
    auto shade = [&](int v, int surface, double a, double b, double footprint) {
      const Surface& sf = surfaces_[surface];
      const float k = sf.light * (0.55f + 0.45f * Texture(sf, a, b, footprint));
      out[v] = cv::Vec3b(cv::saturate_cast<uint8_t>(255 * sf.b * k), cv::saturate_cast<uint8_t>(255 * sf.g * k),
                         cv::saturate_cast<uint8_t>(255 * sf.r * k));
      if (own) own[v] = sf.owner;
      filled[v] = 1;
      --left;
    };
    // A vertical face at horizontal distance t between heights z0 and z1.
    auto vertical = [&](double t, double z0, double z1, int surface, double s, double incidence) {
      int first, last;
      rows(std::atan2(z0 - zc, t), std::atan2(z1 - zc, t), &first, &last);
      for (int v = first; v <= last; ++v) {
        if (filled[v]) continue;
        const double dist = t / cos_elev_[v];
        shade(v, surface, s, zc + tan_elev_[v] * t, dist * pixel_rad / std::max(incidence * cos_elev_[v], 0.15));
      }
    };
    // A horizontal face at height z, seen between horizontal distances t0 and t1.
    auto horizontal = [&](double z, double t0, double t1, int surface, const Box* box) {
      int first, last;
      const double dz = z - zc;
      const double e0 = t0 > 0 ? std::atan2(dz, t0) : (dz < 0 ? -kPi / 2 : kPi / 2);
      const double e1 = std::atan2(dz, t1);
      rows(std::min(e0, e1), std::max(e0, e1), &first, &last);
      for (int v = first; v <= last; ++v) {
        if (filled[v] || tan_elev_[v] == 0) continue;
        const double t = dz / tan_elev_[v];
        if (t < 0) continue;
        const double px = o.x() + t * d.x(), py = o.y() + t * d.y();
        const double dist = t / cos_elev_[v];
        const double footprint = dist * pixel_rad / std::max(std::abs(tan_elev_[v] * cos_elev_[v]), 0.05);
        if (box) {
          const double lx = box->c * (px - box->centre.x()) + box->s * (py - box->centre.y());
          const double ly = -box->s * (px - box->centre.x()) + box->c * (py - box->centre.y());
          shade(v, surface, lx, ly, footprint);
        } else {
          shade(v, surface, px, py, footprint);
        }
      }
    };
    for (size_t n = 0; n < crossings.size() && left > 0; ++n) {
      const Crossing& c = crossings[n];
      if (!c.box) {
        const Segment& sg = walls_[c.index];
        vertical(c.t, sg.z0, sg.z1, sg.surface, c.s, c.incidence);
        continue;
      }
      const Box& b = boxes_[c.index];
      if (c.face >= 0) vertical(c.t, b.z0, b.z1, b.side_surface[c.face], c.s, c.incidence);
      // A box that pokes through a wall: its top or bottom ends at the wall.
      double t_exit = c.t_exit;
      for (size_t m = n + 1; m < crossings.size() && crossings[m].t < t_exit; ++m) {
        if (!crossings[m].box) t_exit = crossings[m].t;
      }
      if (zc > b.z1) horizontal(b.z1, c.t, t_exit, b.top_surface, &b);
      if (zc < b.z0) horizontal(b.z0, c.t, t_exit, b.bottom_surface, &b);
    }
    if (left > 0) {
      for (int v = 0; v < H; ++v) {
        if (filled[v]) continue;
        const double tn = tan_elev_[v];
        const double z = tn < 0 ? 0.0 : ceiling_m_;
        const double t = (z - zc) / tn;
        if (tn == 0 || !std::isfinite(t)) {
          out[v] = cv::Vec3b(0, 0, 0);
          if (own) own[v] = kNothing;
          continue;
        }
        const double px = o.x() + t * d.x(), py = o.y() + t * d.y();
        const double footprint = t / cos_elev_[v] * pixel_rad / std::max(std::abs(tn * cos_elev_[v]), 0.05);
        shade(v, tn < 0 ? floor_surface_ : ceiling_surface_, px, py, footprint);
      }
    }
  }
  cv::transpose(colour_t, *bgr);
  if (owner) cv::transpose(owner_t, *owner);

  if (spec_.brightness_change > 0 || spec_.noise_sigma > 0) {
    cv::RNG rng(static_cast<uint64_t>(seed_) * 0x9e3779b97f4a7c15ull + static_cast<uint64_t>(frame_index) + 1);
    if (spec_.brightness_change > 0) {
      const double gain = 1 + spec_.brightness_change * rng.uniform(-1.0, 1.0);
      bgr->convertTo(*bgr, -1, gain, 0);
    }
    if (spec_.noise_sigma > 0) {
      cv::Mat noise(H, W, CV_16SC3);
      rng.fill(noise, cv::RNG::NORMAL, 0, spec_.noise_sigma);
      cv::Mat sum;
      cv::add(*bgr, noise, sum, cv::noArray(), CV_16SC3);
      sum.convertTo(*bgr, CV_8UC3);
    }
  }
}

}  // namespace semloc::sim
