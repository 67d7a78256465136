#include "localization/frontend/spherical_ransac.h"

#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "core/error.h"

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

RelativePose DecomposeEssential(const Eigen::Matrix3d& E, const std::vector<Eigen::Vector3d>& f1,
                                const std::vector<Eigen::Vector3d>& f2, const std::vector<char>& inlier) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d U = svd.matrixU(), V = svd.matrixV();
  if (U.determinant() < 0) U = -U;
  if (V.determinant() < 0) V = -V;
  Eigen::Matrix3d W;
  W << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Matrix3d rotations[2] = {U * W * V.transpose(), U * W.transpose() * V.transpose()};
  const Eigen::Vector3d u3 = U.col(2);
  RelativePose best;
  best.in_front = -1;
  for (const Eigen::Matrix3d& R : rotations) {
    for (double sign : {1.0, -1.0}) {
      const Eigen::Vector3d t = sign * u3;
      int front = 0;
      for (size_t i = 0; i < f1.size(); ++i) {
        if (!inlier.empty() && !inlier[i]) continue;
        // depth2 * f2 = depth1 * R f1 + t, least squares in (depth1, depth2).
        Eigen::Matrix<double, 3, 2> A;
        A.col(0) = R * f1[i];
        A.col(1) = -f2[i];
        const Eigen::Vector2d depth = A.colPivHouseholderQr().solve(-t);
        if (depth[0] > 0 && depth[1] > 0) ++front;
      }
      if (front > best.in_front) best = {R, t, front};
    }
  }
  return best;
}

bool RansacOptions::IsValid(std::string* error) const {
  if (iterations < 1) return ViolatedConstraint(error, "ransac", "iterations >= 1");
  if (!(confidence > 0 && confidence < 1)) return ViolatedConstraint(error, "ransac", "confidence in (0, 1)");
  if (!(threshold_rad > 0) || !std::isfinite(threshold_rad)) return ViolatedConstraint(error, "ransac", "threshold_rad > 0");
  if (min_correspondences < 8) return ViolatedConstraint(error, "ransac", "min_correspondences >= 8");
  return true;
}

RansacResult SphericalRansac(const std::vector<Eigen::Vector3d>& f1, const std::vector<Eigen::Vector3d>& f2,
                             const RansacOptions& options, Rng* rng) {
  CheckedOptions(options);
  RansacResult best;
  const int n = static_cast<int>(f1.size());
  best.inlier.assign(n, 0);
  if (n < std::max(8, options.min_correspondences)) return best;
  std::vector<int> sample(8), inliers;
  std::vector<char> mask(n), refit_mask(n);
  auto score = [&](const Eigen::Matrix3d& E, std::vector<char>* out) {
    int count = 0;
    for (int i = 0; i < n; ++i) {
      const bool in = GeodesicEpipolarError(E, f1[i], f2[i]) < options.threshold_rad;
      if (out) (*out)[i] = in;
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
    Eigen::Matrix3d E = EssentialFromBearings(f1, f2, sample);
    int count = score(E, &mask);
    if (count > best.inliers && count > 8) {
      // Local optimisation (LO-RANSAC, Chum et al. 2003): a minimal sample's model is
      // noisy; refit on its inliers and keep the refit while it gains support.
      for (int lo = 0; lo < 3; ++lo) {
        inliers.clear();
        for (int i = 0; i < n; ++i)
          if (mask[i]) inliers.push_back(i);
        const Eigen::Matrix3d refit = EssentialFromBearings(f1, f2, inliers);
        const int refit_count = score(refit, &refit_mask);
        if (refit_count <= count) break;
        E = refit;
        count = refit_count;
        mask.swap(refit_mask);
      }
    }
    if (count > best.inliers) {
      best.inliers = count;
      best.essential = E;
      // Iterations for `confidence` of drawing one all-inlier sample at this inlier ratio.
      const double w8 = std::pow(static_cast<double>(count) / n, 8);
      if (w8 >= 1.0) needed = it + 1;
      else if (w8 > 0) {  // in double: at a small inlier ratio the count overflows an int
        needed = static_cast<int>(std::min<double>(options.iterations,
                                                   std::ceil(std::log(1 - options.confidence) / std::log1p(-w8))));
      }
    }
  }
  if (best.inliers < 8) return best;
  score(best.essential, &best.inlier);
  std::vector<int> in;
  for (int i = 0; i < n; ++i)
    if (best.inlier[i]) in.push_back(i);
  const Eigen::Matrix3d refit = EssentialFromBearings(f1, f2, in);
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
