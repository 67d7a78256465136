// RANSAC for the essential matrix between two views of a spherical camera, scored on
// the sphere (the seed's ref. [17], Pathak et al., distortion-resistant spherical visual
// odometry): correspondences are unit bearing vectors f1, f2 with f2^T E f1 = 0,
// E = [t]x R for x2 = R x1 + t. A correspondence's error is the geodesic (angular)
// distance of each bearing from the epipolar great circle of the other,
//   e = (|asin(f2 . n2)| + |asin(f1 . n1)|) / 2,  n2 = E f1 / |E f1|,  n1 = E^T f2 / |E^T f2|,
// not a planar pixel distance. Minimal sets of 8 (linear eight-point algorithm on the
// sphere, projected to the essential manifold); the best model is refit on its inliers.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/rng.h"

namespace semloc {

struct RansacOptions {
  int iterations = 100;          // at most; stops early once 99% sure (adaptive RANSAC)
  double confidence = 0.99;
  double threshold_rad = 0.01;  // ~0.6 deg; synthetic pixel noise 0.5 px at 1920 px is 0.0016 rad
  int min_correspondences = 8;

  bool IsValid(std::string* error) const;  // Ceres' pattern (core/error.h)
};

struct RansacResult {
  bool ok = false;
  Eigen::Matrix3d essential = Eigen::Matrix3d::Zero();
  std::vector<char> inlier;  // per correspondence
  int inliers = 0;
};

double GeodesicEpipolarError(const Eigen::Matrix3d& essential, const Eigen::Vector3d& f1, const Eigen::Vector3d& f2);

// Least-squares essential matrix from >= 8 correspondences (indices into f1/f2).
Eigen::Matrix3d EssentialFromBearings(const std::vector<Eigen::Vector3d>& f1, const std::vector<Eigen::Vector3d>& f2,
                                      const std::vector<int>& indices);

// The relative pose (R, unit t) of x2 = R x1 + t inside an essential matrix: of the four
// decompositions, the one that puts the most inlier correspondences in front of both
// cameras (positive depth along both bearings; on the sphere "in front" is just that).
struct RelativePose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::UnitX();  // unit length
  int in_front = 0;
};
RelativePose DecomposeEssential(const Eigen::Matrix3d& essential, const std::vector<Eigen::Vector3d>& f1,
                                const std::vector<Eigen::Vector3d>& f2, const std::vector<char>& inlier);

RansacResult SphericalRansac(const std::vector<Eigen::Vector3d>& f1, const std::vector<Eigen::Vector3d>& f2,
                             const RansacOptions& options, Rng* rng);

}  // namespace semloc
