// The 360-degree camera's pixels: an equirectangular image of the floor-plan world
// (walls, floor, ceiling and every object box) seen from the camera pose, in the
// conventions of core/equirect.h (pixel (i, j) is the direction of the
// continuous pixel coordinate (i + 0.5, j + 0.5)).
//
// The world is 2.5D: vertical walls and upright boxes over a flat floor under a flat
// ceiling. So each image column is one horizontal ray: it is cast once against every
// wall segment and box footprint, the crossings are sorted by distance, and each gives
// the rows it covers (a wall or box side between its bottom and top elevation, a box top
// seen from above or bottom from below); front to back, the first surface to claim a row
// shades it, and rows left over are floor or ceiling. Exact, no per-pixel ray casting.
//
// Textures are procedural and attached to the surface (coordinates along it, in
// metres), so a feature stays on its surface as the camera moves: three octaves of
// value cells (0.30, 0.11, 0.04 m) with random grey levels hashed from the surface's
// seed, each octave faded out as it shrinks below ~3 pixels (no aliasing shimmer that
// would make features unstable), times a per-surface colour and a fixed directional
// light. Optional per-frame gain change and Gaussian pixel noise come from the frame's
// own seeded stream. Same seed, same pose, same frame index: same bytes.
#pragma once

#include <opencv2/core/mat.hpp>

#include <cstdint>
#include <vector>

#include "core/equirect.h"
#include "core/floor_plan.h"
#include "sim/world/scenario.h"

namespace semloc::sim {

class EquirectRenderer {
 public:
  // What each pixel shows, in the owner image: an object index, or one of these.
  static constexpr int kWall = -1;
  static constexpr int kFloor = -3;
  static constexpr int kCeiling = -4;
  static constexpr int kNothing = -5;  // an open world's horizon

  EquirectRenderer(const FloorPlan& plan, const ImageSpec& spec, uint64_t run_seed);

  // BGR 8-bit image (spec.height x spec.width) from a camera at position (z: height)
  // with heading yaw; frame_index seeds the brightness change and noise. When owner is
  // given it receives a CV_32S image of what each pixel shows.
  void Render(const Eigen::Vector3d& position, double yaw, int64_t frame_index, cv::Mat* bgr,
              cv::Mat* owner = nullptr) const;

  EquirectCamera camera() const { return {spec_.width, spec_.height}; }

 private:
  struct Surface {
    int owner = kWall;
    uint32_t octave_seed[3] = {0, 0, 0};
    double offset_a[3] = {0, 0, 0}, offset_b[3] = {0, 0, 0};
    float b = 0, g = 0, r = 0;  // colour, 0..1
    float light = 1;            // directional shading factor
  };
  struct Segment {  // a wall segment or one side of a box footprint
    Eigen::Vector2d a, b;
    double z0 = 0, z1 = 0;  // bottom and top
    int surface = 0;
  };
  struct Box {
    Eigen::Vector2d centre;
    double c = 1, s = 0;  // cos, sin of yaw
    double hx = 0, hy = 0, z0 = 0, z1 = 0;
    int side_surface[4] = {0, 0, 0, 0};  // -x, +x, -y, +y faces
    int top_surface = 0, bottom_surface = 0;
  };

  static float Texture(const Surface& surface, double a, double b, double footprint);
  int AddSurface(int owner, uint32_t seed, const float bgr[3], float light);

  ImageSpec spec_;
  uint32_t seed_ = 0;
  double ceiling_m_ = 3;
  std::vector<Surface> surfaces_;
  std::vector<Segment> walls_;
  std::vector<Box> boxes_;
  int floor_surface_ = 0, ceiling_surface_ = 0;
  std::vector<double> tan_elev_, cos_elev_;  // per row
};

}  // namespace semloc::sim
