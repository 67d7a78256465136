#include "bench/harness/memory_estimate.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "sim/world/scenario.h"
#include "test_util.h"

namespace semloc::harness {
namespace {

TEST(MemoryEstimate, AddsItsPartsFromTheScenariosRatesAndDuration) {
  sim::Scenario s = sim::ParseScenario(testing::RoomScenarioYaml(), "room.yaml");
  s.duration_s = 100;
  s.sensors.camera.enabled = true, s.sensors.camera.rate_hz = 15;
  s.sensors.laser.enabled = true, s.sensors.laser.rate_hz = 10, s.sensors.laser.beams = 1000;
  s.sensors.features.enabled = false, s.sensors.imu.enabled = false, s.sensors.odometry.enabled = false;
  const MemoryEstimate run = EstimateRunMemory(s, 1000);
  ASSERT_EQ(run.parts.size(), 2u);
  EXPECT_DOUBLE_EQ(run.parts[0].second, 100 * 15 * 1600.0);  // the faster of the two sensors' frames
  EXPECT_DOUBLE_EQ(run.parts[1].second, 1000 * 120.0);
  const MemoryEstimate sim = EstimateSimMemory(s);
  ASSERT_EQ(sim.parts.size(), 2u);  // camera and laser only
  EXPECT_DOUBLE_EQ(sim.parts[1].second, 100 * 10 * 1000 * 6.1 * 2.2);
  EXPECT_DOUBLE_EQ(sim.total(), sim.parts[0].second + sim.parts[1].second);
  // Written as sensors.bin, the streams are not held: only the ground truth's text is.
  const MemoryEstimate binary = EstimateSimMemory(s, DatasetMeta::Storage::kBinary);
  ASSERT_EQ(binary.parts.size(), 1u);
  EXPECT_DOUBLE_EQ(binary.total(), 100 * 15 * 67 * 2.2);
}

TEST(MemoryEstimate, WarnsOnlyBeyondTheBudgetSayingWhy) {
  sim::Scenario s = sim::ParseScenario(testing::RoomScenarioYaml(), "room.yaml");
  s.sensors.camera.enabled = true, s.sensors.camera.rate_hz = 15;
  s.sensors.laser.enabled = false;
  ::testing::internal::CaptureStderr();
  WarnIfOverBudget("semloc run room.yaml", EstimateRunMemory(s, 10000));
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  s.duration_s = 86400, s.sensors.camera.rate_hz = 100;  // 8.64e6 frames x 1.6 kB = 12.9 GiB
  ::testing::internal::CaptureStderr();
  WarnIfOverBudget("semloc run room.yaml", EstimateRunMemory(s, 10000));
  const std::string said = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(said.find("warning: semloc run room.yaml needs about 12.9 GiB (per-frame results 12.9 GiB, particles 1 MiB)"),
            std::string::npos) << said;
  EXPECT_NE(said.find("more than the 4.0 GiB budget"), std::string::npos) << said;
}

// A replay streams its sensor streams: only the ground truth and the per-frame results
// count, whatever the size of the sensor files.
TEST(MemoryEstimate, AReplayCountsItsFramesNotItsSensorFiles) {
  const std::filesystem::path dir = testing::FreshTempDir("semloc_replay_estimate");
  std::ofstream(dir / "groundtruth.tum") << std::string(67000, 'x');  // 1000 lines' worth
  std::ofstream(dir / "features.csv") << std::string(5000000, 'x');
  const MemoryEstimate e = EstimateReplayMemory(dir.string());
  ASSERT_EQ(e.parts.size(), 2u);
  EXPECT_DOUBLE_EQ(e.parts[0].second, 1000 * 1600.0);
  EXPECT_DOUBLE_EQ(e.parts[1].second, 67000 * 2.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace semloc::harness
