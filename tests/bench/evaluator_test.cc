// The evaluator on hand-made runs: convergence needs the filter localized as well as
// close, lost frames are counted apart from the errors, and the after-convergence
// statistics (max, frames over 1 m) are of the frames that counted; `semloc eval` scores
// a run's own trajectory as the run did.
#include "bench/harness/evaluator.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "test_util.h"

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

namespace semloc::harness {
namespace {

// `semloc eval` of a run's own estimate.tum (with its estimate_covariance.csv beside it)
// gives the run's evaluation: the same convergence, errors, lost frames, NEES and kidnap
// recovery, to the precision the files are written with.
TEST(EvalCommand, ARunsOwnEstimateGivesItsMetrics) {
  namespace fs = std::filesystem;
  const fs::path dir = testing::FreshTempDir("semloc_eval_command");
  std::ofstream(dir / "room.yaml") << testing::RoomScenarioYaml();
  const std::string room = (dir / "room.yaml").string(), data = (dir / "data").string(), run = (dir / "run").string();
  const std::string set = " --set duration=45 --set 'trajectory.kidnaps=[{t: 25, to: [8.5, 6.5, 3.0], resume: 2}]'";
  std::string out;
  ASSERT_EQ(testing::Semloc("sim " + room + set + " -q -o " + data, dir, &out), 0) << out;
  ASSERT_EQ(testing::Semloc("run " + room + set + " --set localization.filter.particles=1000 --dataset " + data +
                                " -q -o " + run, dir, &out), 0) << out;
  ASSERT_EQ(testing::Semloc("eval " + data + " " + run + "/estimate.tum -q -o " + (dir / "eval").string(), dir, &out), 0)
      << out;
  const nlohmann::json a = nlohmann::json::parse(testing::Slurp(dir / "run" / "metrics.json"));
  const nlohmann::json b = nlohmann::json::parse(testing::Slurp(dir / "eval" / "metrics.json"));
  ASSERT_TRUE(a.at("convergence_time_s").is_number()) << a.dump(1);  // the run converged, and was kidnapped
  ASSERT_EQ(a.at("kidnap_recovery_s").size(), 1u);
  for (const char* key : {"/convergence_time_s", "/kidnap_recovery_s/0", "/position_error_m/mean", "/position_error_m/std",
                          "/position_error_m/rmse", "/position_error_m/p95", "/position_error_m/max",
                          "/orientation_error_rad/mean", "/orientation_error_rad/p95", "/whole_run/position_error_m/mean",
                          "/whole_run/orientation_error_rad/mean", "/position_nees/mean", "/position_sigma_m/mean"}) {
    const nlohmann::json::json_pointer p(key);
    ASSERT_TRUE(a.contains(p) && b.contains(p)) << key;
    if (a.at(p).is_null()) {
      EXPECT_TRUE(b.at(p).is_null()) << key;
      continue;
    }
    // estimate.tum keeps 1e-6 m: an error e of a centimetre is then known to 1e-4 of
    // itself, and the NEES (e^2 over a small variance) to about twice that.
    const double relative = std::string(key).find("nees") != std::string::npos ? 1e-3 : 1e-5;
    EXPECT_NEAR(a.at(p).get<double>(), b.at(p).get<double>(), relative * std::max(1.0, std::abs(a.at(p).get<double>())))
        << key;
  }
  for (const char* key : {"/frames", "/lost_frames", "/frames_over_1m", "/position_error_m/frames", "/whole_run/lost_frames"}) {
    const nlohmann::json::json_pointer p(key);
    EXPECT_EQ(a.at(p), b.at(p)) << key;
  }
  EXPECT_EQ(b.at("method"), "external");
  EXPECT_EQ(b.at("scenario"), "room");
  EXPECT_TRUE(fs::exists(dir / "eval" / "errors.csv") && fs::exists(dir / "eval" / "trajectory.png"));
  // Without the companion every frame counts as localized; a trajectory off the truth's
  // clock pairs with nothing; a dataset without poses has nothing to score against.
  fs::copy_file(dir / "run" / "estimate.tum", dir / "alone.tum");
  ASSERT_EQ(testing::Semloc("eval " + data + " " + (dir / "alone.tum").string() + " -q -o " + (dir / "alone").string(), dir,
                            &out), 0) << out;
  const nlohmann::json c = nlohmann::json::parse(testing::Slurp(dir / "alone" / "metrics.json"));
  EXPECT_EQ(c.at("whole_run").at("lost_frames"), 0);
  std::ofstream(dir / "late.tum") << "1000.5 1 1 0 0 0 0 1\n";
  EXPECT_EQ(testing::Semloc("eval " + data + " " + (dir / "late.tum").string(), dir, &out), 2);
  EXPECT_NE(out.find("no pose within --max-dt"), std::string::npos) << out;
  std::ofstream(dir / "data" / "groundtruth.tum", std::ios::trunc) << "";
  EXPECT_EQ(testing::Semloc("eval " + data + " " + run + "/estimate.tum", dir, &out), 2);
  EXPECT_NE(out.find("has no poses"), std::string::npos) << out;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace semloc::harness
