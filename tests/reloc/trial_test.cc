// `semloc run` and `semloc reloc eval` run one laser localizer: a trial of the eval,
// given to the pipeline semloc run's options reader builds from the same scenario and
// --set keys, relocalizes and estimates bit for bit as the eval's own pipeline does.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <unistd.h>
#include <vector>

#include "bench/harness/reloc.h"
#include "bench/harness/reloc_scene.h"
#include "bench/harness/reloc_trial.h"
#include "localization/laser_localizer.h"
#include "localization/reloc/relocation_net.h"

namespace semloc {
namespace {

namespace fs = std::filesystem;

TEST(RelocTrial, RunAndEvalDriveOneTrialThroughTheSameRelocalizer) {
  const fs::path dir = fs::temp_directory_path() / ("semloc_reloc_trial_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string corridor = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/corridor_symmetric.yaml";
  // A small 8-mode model of the corridor (the behaviour compared, not its quality).
  harness::RelocTrainArgs train;
  train.scenarios = {corridor};
  train.output = (dir / "m8.pt").string();
  train.samples_per_scene = 64;
  train.epochs = 1;
  train.size_px = 16;
  train.m_per_px = 1.0;
  train.modes = 8;
  train.threads = 1;
  train.quiet = true;
  ASSERT_EQ(harness::RunRelocTrain(train), 0);
  const RelocationNet net = RelocationNet::Load(train.output);

  // The README's protocol as semloc run's keys: several queries, a large first cloud,
  // the verifier; and the eval's fixed choices for Relo-Net + PF (no random particles,
  // one round per trial).
  const std::vector<std::string> keys = {
      "localization.reloc.model=" + train.output,  "localization.reloc.queries=5",
      "localization.filter.particles=500",          "localization.filter.initial_particles=3000",
      "localization.filter.laser.verify.enabled=true", "localization.filter.augmented.alpha_slow=0",
      "localization.filter.augmented.alpha_fast=0", "localization.reloc.trigger=1"};
  const auto scenes = harness::ScenesOfModel({corridor}, keys, net, train.output);
  const harness::Scene& sc = *scenes[0];
  const PipelineOptions& run = sc.pipeline;  // what `semloc run --set ...` builds
  ASSERT_TRUE(run.relocalizer_predictor);
  ASSERT_TRUE(run.laser_verifier.enabled);

  const sim::ScanSequence trial = harness::SiteTrial(sc, harness::Sites(sc, 1)[0], 0, 7, "trial", 8.0);
  const double rate = sc.scenario.sensors.laser.rate_hz;
  const harness::TrialInput in{trial.scans, trial.odom, trial.truth, rate};
  const harness::MethodSettings settings{500, 3000, 2.0, 0.5, 0.05, 5, 7};
  const PipelineOptions eval = harness::MethodOptions(harness::kReloNet, sc, 0, in, &net, settings, "trial");

  PipelineOptions run_same_stream = run;
  run_same_stream.filter.seed = eval.filter.seed;  // the one difference: each trial's RNG stream
  LaserLocalizer a(sc.grid, eval), b(sc.grid, run_same_stream);
  PoseEstimate last;
  for (size_t k = 0; k < trial.scans.size(); ++k) {
    SensorFrame frame;
    frame.index = static_cast<int64_t>(k);
    frame.t = k / rate;
    frame.odom = {trial.odom[k]};
    frame.scan = trial.scans[k];
    const PoseEstimate pa = a.Process(frame).pose, pb = b.Process(frame).pose;
    ASSERT_EQ(pa.x, pb.x) << "scan " << k;
    ASSERT_EQ(pa.y, pb.y) << "scan " << k;
    ASSERT_EQ(pa.theta, pb.theta) << "scan " << k;
    last = pa;
  }
  // One round: five queries 1 s apart, the same fused modes seeded in both.
  ASSERT_TRUE(a.last_relocalization() && b.last_relocalization());
  const Relocalizer::Round &ra = *a.last_relocalization(), &rb = *b.last_relocalization();
  ASSERT_EQ(ra.query_scans.size(), 5u);
  EXPECT_EQ(ra.query_scans, rb.query_scans);
  EXPECT_EQ(ra.query_scans[1] - ra.query_scans[0], static_cast<int>(std::lround(rate)));
  EXPECT_TRUE(ra.first && ra.in_map);
  ASSERT_FALSE(ra.modes.empty());
  ASSERT_EQ(ra.modes.size(), rb.modes.size());
  for (size_t i = 0; i < ra.modes.size(); ++i) {
    EXPECT_EQ(ra.modes[i].x, rb.modes[i].x);
    EXPECT_EQ(ra.modes[i].weight, rb.modes[i].weight);
  }
  // And the eval's own trial runner, on that pipeline, gives the last estimate above.
  LaserLocalizer c(sc.grid, eval);
  const harness::TrialOutcome out = harness::RunTrial(&c, in, 0);
  EXPECT_EQ(out.last.x, last.x);
  EXPECT_EQ(out.last.theta, last.theta);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace semloc
