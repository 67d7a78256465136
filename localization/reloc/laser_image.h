// The seed's laser processor (Relocation-Net, Sec. IV-A): a 2D scan becomes images in
// the robot frame, robot at the centre, forward up, left to the left; size_px square at
// m_per_px metres per pixel. Six channels per scan:
//   0 hits      endpoints per pixel, min(count, 4) / 4      } the seed's "RGB image"
//   1 range     endpoint range / range_max (largest in the pixel)  } of the scan
//   2 bearing   endpoint beam angle, (a - angle_min) / fov  }
//   3 free      a beam passed through (ray cast from the robot to the endpoint)
//   4 occupied  an endpoint lies here                         } the local occupancy grid
//   5 unknown   neither                                       }
// No-return beams (>= range_max, < range_min, NaN) add nothing. Values are 0..1.
// Stacks: 3 channels = channels 0-2 of the newest scan, 6 = all six of the newest,
// 12 = six each of the two newest, 18 = of the three newest (oldest first).
#pragma once

#include <string>
#include <vector>

#include "core/messages.h"

namespace semloc {

struct LaserImageOptions {
  int channels = 18;  // 3, 6, 12 or 18
  int size_px = 64;
  double m_per_px = 0.25;
  // Not in the seed: draw the scans in a "canonical" frame, the robot frame turned by
  // the newest scan's dominant wall direction phi (mod 90 deg; CanonicalRotation). In a
  // building whose walls meet at right angles the image then takes one of 4
  // orientations instead of every heading, and the network regresses the heading of
  // that frame, theta + phi.
  bool canonical = false;

  bool IsValid(std::string* error) const;  // Ceres' pattern (core/error.h)
};

// The dominant direction of a scan's surfaces modulo 90 degrees, in (-pi/4, pi/4]:
// the circular mean of 4x the directions of short chords between neighbouring
// endpoints. 0 for a scan with too few chords.
double CanonicalRotation(const LaserScan& scan);

bool ValidLaserImageChannels(int channels);
int ScansForChannels(int channels);  // 1, 1, 2, 3

// scans: the newest ScansForChannels(channels) scans, oldest first. Returns
// channels x size_px x size_px floats (channel-major, row-major). With
// options.canonical, *rotation receives the phi the image was turned by (else 0).
std::vector<float> LaserImage(const std::vector<const LaserScan*>& scans, const LaserImageOptions& options,
                              double* rotation = nullptr);

}  // namespace semloc
