#include "bench/harness/sweep.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "test_util.h"

namespace semloc {
namespace {

namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

class SweepTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = semloc::testing::FreshTempDir("semloc_sweep_test");
    std::ofstream(dir_ / "room.yaml") << semloc::testing::RoomScenarioYaml();
    std::ofstream(dir_ / "sweep.yaml") << "name: t\nscenarios: [room.yaml]\nseeds: [3, 4]\nset: {duration: 4}\n"
                                          "grid:\n  localization.feature_points: [true, false]\n"
                                          "  sensors.camera.miss_base: [0.1, 0.5]\n"
                                          "plots:\n  - {x: sensors.camera.miss_base, metric: position_error_mean_m, "
                                          "series: localization.feature_points}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  int Sweep(const std::string& out, int index = 0, int count = 1) {
    harness::SweepArgs a;
    a.sweep = (dir_ / "sweep.yaml").string();
    a.output = (dir_ / out).string();
    a.shard_index = index, a.shard_count = count;
    a.jobs = 2;
    a.quiet = true;
    return harness::RunSweep(a);
  }
  fs::path dir_;
};

TEST_F(SweepTest, TwoShardsMergedEqualOneRun) {
  ASSERT_EQ(Sweep("single"), 0);
  ASSERT_EQ(Sweep("a", 0, 2), 0);
  ASSERT_EQ(Sweep("b", 1, 2), 0);
  // Shard 0 holds the even cells only.
  EXPECT_TRUE(fs::exists(dir_ / "a" / "cells" / "0000" / "metrics.json"));
  EXPECT_FALSE(fs::exists(dir_ / "a" / "cells" / "0001"));
  harness::SweepMergeArgs m;
  m.shards = {(dir_ / "a").string(), (dir_ / "b").string()};
  m.output = (dir_ / "merged").string();
  m.quiet = true;
  ASSERT_EQ(harness::RunSweepMerge(m), 0);
  for (const char* f : {"results.csv", "summary.md", "summary.csv", "sweep.json",
                        "position_error_mean_m_vs_sensors.camera.miss_base.png"}) {
    EXPECT_FALSE(Read(dir_ / "single" / f).empty()) << f;
    EXPECT_EQ(Read(dir_ / "single" / f), Read(dir_ / "merged" / f)) << f;
  }
  // 2 x 2 configurations x 2 seeds = 8 cells, one CSV row each.
  const std::string csv = Read(dir_ / "single" / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 9);
  EXPECT_NE(csv.find("0,0,room,3,\"true\",\"0.1\""), std::string::npos) << csv;
  // A merge missing a shard names the missing cells.
  m.shards = {(dir_ / "a").string()};
  m.output = (dir_ / "partial").string();
  try {
    harness::RunSweepMerge(m);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("4 cell(s) in no shard: 0001"), std::string::npos) << e.what();
  }
}

TEST_F(SweepTest, ResumesSkippingFinishedCells) {
  ASSERT_EQ(Sweep("r", 0, 2), 0);
  const auto stamp = fs::last_write_time(dir_ / "r" / "cells" / "0000" / "metrics.json");
  ASSERT_EQ(Sweep("r"), 0);  // the whole sweep into the same directory: only odd cells run
  EXPECT_EQ(fs::last_write_time(dir_ / "r" / "cells" / "0000" / "metrics.json"), stamp);
  EXPECT_TRUE(fs::exists(dir_ / "r" / "cells" / "0007" / "metrics.json"));
  EXPECT_EQ(Read(dir_ / "r" / "summary.md").find("8 of 8 cells") != std::string::npos, true);
}

TEST(ShippedSweeps, EveryShippedSweepIsValid) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(std::string(SEMLOC_SOURCE_DIR) + "/scenarios/sweeps")) {
    if (e.path().extension() != ".yaml") continue;
    harness::SweepArgs a;
    a.sweep = e.path().string();
    a.list = true;
    ::testing::internal::CaptureStdout();
    EXPECT_EQ(harness::RunSweep(a), 0) << e.path();
    const std::string out = ::testing::internal::GetCapturedStdout();
    EXPECT_NE(out.find(" cells"), std::string::npos) << e.path();
    ++files;
  }
  EXPECT_GE(files, 5);
}

TEST_F(SweepTest, BadSweepsAreClearErrors) {
  auto error = [&](const std::string& text) -> std::string {
    std::ofstream(dir_ / "sweep.yaml") << text;
    try {
      Sweep("bad");
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error("name: t\nscenarios: [room.yaml]\ngrid: {localization.nope: [1]}\n").find("localization.nope"),
            std::string::npos);
  EXPECT_NE(error("name: t\nscenarios: []\n").find("key 'scenarios'"), std::string::npos);
  EXPECT_NE(error("name: t\nscenarios: [room.yaml]\nseeds: 0\n").find("key 'seeds'"), std::string::npos);
  EXPECT_NE(error("name: t\nscenarios: [room.yaml]\ngrid: {duration: [2]}\nplots: [{x: seed, metric: position_error_mean_m}]\n")
                .find("plots"),
            std::string::npos);
  EXPECT_NE(error("name: t\nscenarios: [room.yaml]\nfoo: 1\n").find("foo"), std::string::npos);
  harness::SweepArgs a;
  EXPECT_THROW(harness::ParseShard("2/2", &a), InputError);
  EXPECT_THROW(harness::ParseShard("x", &a), InputError);
  harness::ParseShard("1/3", &a);
  EXPECT_EQ(a.shard_index, 1);
  EXPECT_EQ(a.shard_count, 3);
}

}  // namespace
}  // namespace semloc
