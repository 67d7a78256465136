// Spherical RANSAC on synthetic correspondences with known motion.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "localization/frontend/spherical_ransac.h"

namespace semloc {
namespace {

Eigen::Matrix3d Skew(const Eigen::Vector3d& t) {
  Eigen::Matrix3d m;
  m << 0, -t.z(), t.y(), t.z(), 0, -t.x(), -t.y(), t.x(), 0;
  return m;
}

TEST(SphericalRansac, RecoversTheEssentialMatrixAndRejectsOutliers) {
  Rng rng(3);
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d t = Eigen::Vector3d(0.3, -0.1, 0.05);
  std::vector<Eigen::Vector3d> f1, f2;
  std::vector<bool> outlier;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(rng.Uniform(-5, 5), rng.Uniform(-5, 5), rng.Uniform(-1, 2));  // all around: 360 deg
    if (p.norm() < 1) continue;
    Eigen::Vector3d q = R * p + t;
    const bool bad = rng.Bernoulli(0.2);
    if (bad) q = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal());
    f1.push_back(p.normalized());
    f2.push_back(q.normalized());
    outlier.push_back(bad);
  }
  RansacOptions options;
  options.threshold_rad = 0.002;
  const RansacResult r = SphericalRansac(f1, f2, options, &rng);
  ASSERT_TRUE(r.ok);
  Eigen::Matrix3d expected = Skew(t) * R;
  expected /= expected.norm();
  Eigen::Matrix3d got = r.essential / r.essential.norm();
  if ((got - expected).norm() > (got + expected).norm()) got = -got;
  EXPECT_LT((got - expected).norm(), 1e-6);
  int wrong = 0;
  for (size_t i = 0; i < f1.size(); ++i) wrong += r.inlier[i] == outlier[i];
  EXPECT_LE(wrong, 2);  // an outlier may fall on its epipolar curve by chance
  // The error is angular: a bearing rotated off the epipolar plane by 0.01 rad scores ~0.01 / 2 per side.
  EXPECT_NEAR(GeodesicEpipolarError(Skew(Eigen::Vector3d::UnitX()), Eigen::Vector3d::UnitY(),
                                    Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()) * Eigen::Vector3d::UnitY()),
              0.01, 1e-9);
}

}  // namespace
}  // namespace semloc
