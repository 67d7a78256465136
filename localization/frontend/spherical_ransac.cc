#include "localization/frontend/spherical_ransac.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

namespace semloc {

double GeodesicEpipolarError(const Eigen::Matrix3d& E, const Eigen::Vector3d& f1, const Eigen::Vector3d& f2) {
  const Eigen::Vector3d n2 = E * f1, n1 = E.transpose() * f2;
  const double l2 = n2.norm(), l1 = n1.norm();
  if (l2 < 1e-12 || l1 < 1e-12) return 0.0;  // f on the epipole: consistent with any plane
  const double e2 = std::asin(std::clamp(std::abs(f2.dot(n2)) / l2, 0.0, 1.0));
  const double e1 = std::asin(std::clamp(std::abs(f1.dot(n1)) / l1, 0.0, 1.0));
  return 0.5 * (e1 + e2);
}

Eigen::Matrix3d EssentialFromBearings(const std::vector<Eigen::Vector3d>& f1, const std::vector<Eigen::Vector3d>& f2,
                                      const std::vector<int>& idx) {
  Eigen::MatrixXd A(idx.size(), 9);
  for (size_t r = 0; r < idx.size(); ++r) {
    const Eigen::Vector3d& a = f1[idx[r]];
    const Eigen::Vector3d& b = f2[idx[r]];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) A(r, 3 * i + j) = b[i] * a[j];  // f2^T E f1 = sum b_i E_ij a_j
  }
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullV);
  const Eigen::VectorXd e = svd.matrixV().col(8);
  Eigen::Matrix3d E;
  E << e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8];
  Eigen::JacobiSVD<Eigen::Matrix3d> s(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return s.matrixU() * Eigen::Vector3d(1, 1, 0).asDiagonal() * s.matrixV().transpose();
}

RansacResult SphericalRansac(const std::vector<Eigen::Vector3d>& f1, const std::vector<Eigen::Vector3d>& f2,
                             const RansacOptions& options, Rng* rng) {
  RansacResult best;
  const int n = static_cast<int>(f1.size());
  best.inlier.assign(n, 0);
  if (n < std::max(8, options.min_correspondences)) return best;
  std::vector<int> sample(8);
  auto score = [&](const Eigen::Matrix3d& E, std::vector<char>* mask) {
    int count = 0;
    for (int i = 0; i < n; ++i) {
      const bool in = GeodesicEpipolarError(E, f1[i], f2[i]) < options.threshold_rad;
      if (mask) (*mask)[i] = in;
      count += in;
    }
    return count;
  };
  int needed = options.iterations;
  for (int it = 0; it < std::min(needed, options.iterations); ++it) {
    for (int k = 0; k < 8; ++k) {  // 8 distinct indices
      int c;
      do c = rng->UniformInt(n);
      while (std::find(sample.begin(), sample.begin() + k, c) != sample.begin() + k);
      sample[k] = c;
    }
    const Eigen::Matrix3d E = EssentialFromBearings(f1, f2, sample);
    const int count = score(E, nullptr);
    if (count > best.inliers) {
      best.inliers = count;
      best.essential = E;
      // Iterations for `confidence` of drawing one all-inlier sample at this inlier ratio.
      const double w8 = std::pow(static_cast<double>(count) / n, 8);
      if (w8 >= 1.0) needed = it + 1;
      else if (w8 > 0) needed = static_cast<int>(std::ceil(std::log(1 - options.confidence) / std::log(1 - w8)));
    }
  }
  if (best.inliers < 8) return best;
  score(best.essential, &best.inlier);
  std::vector<int> in;
  for (int i = 0; i < n; ++i)
    if (best.inlier[i]) in.push_back(i);
  const Eigen::Matrix3d refit = EssentialFromBearings(f1, f2, in);
  std::vector<char> mask(n);
  const int count = score(refit, &mask);
  if (count >= best.inliers) {
    best.essential = refit;
    best.inlier = mask;
    best.inliers = count;
  }
  best.ok = true;
  return best;
}

}  // namespace semloc
