// The evaluator on hand-made runs: convergence needs the filter localized as well as
// close, lost frames are counted apart from the errors, and the after-convergence
// statistics (max, frames over 1 m) are of the frames that counted.
#include "bench/harness/evaluator.h"

#include <gtest/gtest.h>

#include <vector>

namespace semloc::harness {
namespace {

// 30 s at 10 Hz along x; the estimate is `error` m off in y at every frame.
struct Trial {
  std::vector<GroundTruthPose> truth;
  std::vector<Eigen::Vector3d> estimates;
  std::vector<bool> localized;
  explicit Trial(double error) {
    for (int i = 0; i < 300; ++i) {
      GroundTruthPose g;
      g.t = 100 + 0.1 * i;
      g.position = Eigen::Vector3d(0.1 * i, 0, 0);
      g.yaw = 0;
      truth.push_back(g);
      estimates.emplace_back(0.1 * i, error, 0);
      localized.push_back(true);
    }
  }
};

TEST(Evaluator, ConvergesWhenLocalizedAndCloseForTenSeconds) {
  Trial run(0.2);
  for (int i = 0; i < 50; ++i) run.localized[i] = false;  // lost, though close, for 5 s
  const Evaluation e = Evaluate(run.truth, run.estimates, {}, {}, run.localized);
  ASSERT_TRUE(e.convergence_time_s);
  EXPECT_NEAR(*e.convergence_time_s, 5.0, 1e-9);
  EXPECT_EQ(e.position.count, 250u);
  EXPECT_EQ(e.lost_frames, 0u);  // all before convergence
  EXPECT_EQ(e.lost_frames_all, 50u);
  // Without the flags every frame is localized: converged from the start.
  const Evaluation plain = Evaluate(run.truth, run.estimates, {});
  EXPECT_NEAR(*plain.convergence_time_s, 0.0, 1e-9);
  EXPECT_EQ(plain.lost_frames_all, 0u);
}

TEST(Evaluator, LostFramesAfterConvergenceAreCountedApartFromTheErrors) {
  Trial run(0.2);
  // Frames 150..159 lost with a far guess (30 m), frames 200..204 localized but 3 m off.
  for (int i = 150; i < 160; ++i) run.localized[i] = false, run.estimates[i].y() = 30;
  for (int i = 200; i < 205; ++i) run.estimates[i].y() = 3;
  const Evaluation e = Evaluate(run.truth, run.estimates, {}, {}, run.localized);
  ASSERT_TRUE(e.convergence_time_s);
  EXPECT_EQ(e.lost_frames, 10u);
  EXPECT_EQ(e.frames_over_1m, 5u);
  EXPECT_EQ(e.position.count, 290u);
  EXPECT_NEAR(e.position.max, 3.0, 1e-9);  // the lost frames' 30 m is no claimed error
  EXPECT_NEAR(e.position.mean, (285 * 0.2 + 5 * 3.0) / 290, 1e-9);
  EXPECT_NEAR(e.position_all.max, 30.0, 1e-9);  // the whole run shows every frame
}

}  // namespace
}  // namespace semloc::harness

namespace semloc::harness {
namespace {

TEST(Evaluator, AFaultsRecoveryIsWhenTheErrorStaysUnderHalfAMetreForTwoSeconds) {
  Evaluation e;
  for (int i = 0; i <= 300; ++i) {  // 10 Hz for 30 s: 0.1 m, 3 m during [10, 15), then 0.8 m until 16, 0.1 m
    const double t = i * 0.1;
    e.t.push_back(t);
    e.position_error.push_back(t >= 10 && t < 15 ? 3.0 : t >= 15 && t < 16 ? 0.8 : t >= 17 && t < 17.5 ? 0.6 : 0.1);
  }
  const FaultFigures f = EvaluateFault(e, 10, 15);
  EXPECT_NEAR(f.during.mean, 3.0, 1e-12);
  EXPECT_EQ(f.during.count, 50u);
  ASSERT_TRUE(f.recovery_s);
  // 16.0 .. 17.0 is under 0.5 m but not for 2 s (0.6 m at 17.0 .. 17.5); from 17.5 it holds.
  EXPECT_NEAR(*f.recovery_s, 2.5, 1e-9);
  EXPECT_EQ(f.after.count, 100u);
  // A fault to the end of the run has nothing to recover from.
  EXPECT_FALSE(EvaluateFault(e, 20, INFINITY).recovery_s);
  // One that never recovers.
  for (double& v : e.position_error) v = v > 0.2 ? v : 0.7;
  EXPECT_FALSE(EvaluateFault(e, 10, 15).recovery_s);
}

}  // namespace
}  // namespace semloc::harness
