// The recorded dataset: byte-identical for a seed, read back through FrameSource, and
// damaged files rejected (or glitches skipped and counted) with file and line.
#include "core/dataset.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bench/harness/commands.h"
#include "core/error.h"
#include "test_util.h"

namespace semloc {
namespace {
namespace fs = std::filesystem;

using testing::Slurp;

// Reads every frame of a dataset (the reader streams: a damaged row is reported, or
// counted, when its frame is read) and returns what was skipped.
GlitchCounts ReadAll(const fs::path& dir, ReadOptions options = {}) {
  DatasetReader reader(dir.string(), options);
  for (SensorFrame f; reader.Next(&f);) {
  }
  return reader.glitches();
}

class DatasetTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("semloc_dataset_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    std::ofstream(root_ / "room.yaml") << testing::RoomScenarioYaml();
    for (const char* name : {"a", "b"}) {
      harness::SimArgs args;
      args.scenario = (root_ / "room.yaml").string();
      args.output_dir = (root_ / name).string();
      args.images = true;  // rendered at the default 1024 x 512
      args.quiet = true;
      ASSERT_EQ(harness::RunSimCommand(args), 0);
    }
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  // A copy of dataset a whose file `name` has line `line` (1-based) replaced.
  fs::path Damaged(const std::string& name, int line, const std::string& replacement) {
    const fs::path dir = root_ / ("damaged_" + name + std::to_string(line));
    fs::remove_all(dir);
    fs::copy(root_ / "a", dir);
    fs::create_directory_symlink(root_ / "a" / "images", dir / "images");  // the frames' images, unchanged
    std::stringstream in(Slurp(dir / name));
    std::string out, row;
    for (int k = 1; std::getline(in, row); ++k) out += (k == line ? replacement : row) + "\n";
    std::ofstream(dir / name, std::ios::trunc) << out;
    return dir;
  }

  static fs::path root_;
};
fs::path DatasetTest::root_;

TEST_F(DatasetTest, SameSeedGivesByteIdenticalDatasets) {
  int files = 0, images = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root_ / "a")) {
    if (entry.is_directory()) continue;
    const fs::path relative = fs::relative(entry.path(), root_ / "a");
    const fs::path other = root_ / "b" / relative;
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(Slurp(entry.path()), Slurp(other)) << relative;
    ++(relative.parent_path() == "images" ? images : files);
  }
  // The 10 files of docs/dataset-format.md, floorplan.png and detections.png; an image
  // per frame.
  EXPECT_EQ(files, 12);
  EXPECT_EQ(images, 91);
  EXPECT_FALSE(fs::exists(root_ / "a" / "images.partial"));
}

TEST_F(DatasetTest, ReaderReplaysTheFrames) {
  DatasetReader reader((root_ / "a").string());
  EXPECT_EQ(reader.size(), 91u);  // 6 s at 15 Hz, frames 0..90
  EXPECT_EQ(reader.map().objects.size(), 5u);
  SensorFrame f;
  long imu = 0, odom = 0, scans = 0, detections = 0;
  double last_t = -1;
  while (reader.Next(&f)) {
    EXPECT_GT(f.t, last_t);
    last_t = f.t;
    for (const ImuSample& s : f.imu) EXPECT_LE(s.t, f.t + 1e-9);
    imu += static_cast<long>(f.imu.size());
    odom += static_cast<long>(f.odom.size());
    scans += f.scan ? 1 : 0;
    ASSERT_TRUE(f.camera);
    detections += static_cast<long>(f.camera->detections.size());
    ASSERT_EQ(f.camera->image.cols, 1024);  // the rendered frame, loaded with its frame
    ASSERT_EQ(f.camera->image.rows, 512);
  }
  EXPECT_EQ(imu, 1201);
  EXPECT_EQ(odom, 121);
  EXPECT_EQ(scans, 61);
  EXPECT_GT(detections, 91);
  EXPECT_EQ(reader.glitches().Total(), 0);
  EXPECT_EQ(ReadGroundTruth((root_ / "a").string()).size(), 91u);
}

TEST_F(DatasetTest, MissingImageIsSkippedAndCountedOrAnErrorAndAWrongSizeIsAnError) {
  const fs::path dir = root_ / "missing_image";
  fs::remove_all(dir);
  fs::copy(root_ / "a", dir, fs::copy_options::recursive);
  fs::remove(dir / "images" / "000007.png");
  SensorFrame f;
  {
    DatasetReader reader(dir.string());
    int without = 0;
    while (reader.Next(&f)) without += f.camera->image.empty();
    EXPECT_EQ(without, 1);
    EXPECT_EQ(reader.glitches().Total(), 1);
  }
  DatasetReader strict(dir.string(), ReadOptions{true});
  try {
    while (strict.Next(&f)) {
    }
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000007.png"), std::string::npos) << e.what();
  }
  fs::copy_file(root_ / "a" / "images" / "000003.png", dir / "images" / "000007.png");
  cv::Mat small(10, 20, CV_8UC3, cv::Scalar(1, 2, 3));
  ASSERT_TRUE(cv::imwrite((dir / "images" / "000008.png").string(), small));
  DatasetReader reader(dir.string());
  try {
    while (reader.Next(&f)) {
    }
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("expected a 1024x512 image, found 20x10"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetTest, MissingFileIsAnErrorNamingIt) {
  const fs::path dir = root_ / "missing";
  fs::remove_all(dir);
  fs::copy(root_ / "a", dir);
  fs::remove(dir / "imu.csv");
  try {
    DatasetReader reader(dir.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("imu.csv: cannot open file"), std::string::npos) << e.what();
  }
}

TEST_F(DatasetTest, BadRowIsAnErrorWithFileAndLine) {
  const fs::path dir = Damaged("detections.csv", 3, "0,door,12.0,abc,3,4,0.9");
  try {
    ReadAll(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("detections.csv:3: column 'v': expected a number, found 'abc'"),
              std::string::npos)
        << e.what();
  }
  const fs::path dir2 = Damaged("imu.csv", 5, "0.02,1,2,3");
  EXPECT_THROW(ReadAll(dir2), InputError);
}

// An integer field holding a float too big for it (1e300 to int was undefined behaviour
// inside nlohmann's get<int>(), found by tests/fuzz/dataset), a fraction, a negative seed
// or an int overflow: each is an error naming meta.json and the key.
TEST(DatasetMeta, IntegerKeysTakeOnlyIntegersThatFit) {
  DatasetMeta meta;
  meta.scenario = "s", meta.seed = 7, meta.duration_s = 1, meta.camera = EquirectCamera{64, 32};
  const std::string good = DatasetMetaToJson(meta);
  EXPECT_EQ(DatasetMetaFromJson(good, "meta.json").camera->width, 64);
  for (const auto& [from, to, key] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"\"version\": 1", "\"version\": 1e300", "version"},
           {"\"seed\": 7", "\"seed\": -7", "seed"},
           {"\"seed\": 7", "\"seed\": 7.5", "seed"},
           {"\"width\": 64", "\"width\": 4294967360", "width"},
           {"\"height\": 32", "\"height\": -1e300", "height"}}) {
    std::string text = good;
    ASSERT_NE(text.find(from), std::string::npos) << from << " in " << text;
    text.replace(text.find(from), from.size(), to);
    try {
      DatasetMetaFromJson(text, "meta.json");
      ADD_FAILURE() << to;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("meta.json: bad meta.json: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("key '" + key + "': expected an integer"), std::string::npos) << e.what();
    }
  }
}

TEST_F(DatasetTest, NanIsAnErrorWhenStrictAndSkippedAndCountedOtherwise) {
  const fs::path dir = Damaged("imu.csv", 10, "0.040000,nan,0,0,0,0,9.81");
  try {
    ReadAll(dir, {.strict = true});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("imu.csv:10: non-finite value"), std::string::npos) << e.what();
  }
  const GlitchCounts tolerant = ReadAll(dir);
  EXPECT_EQ(tolerant.Total(), 1);
  EXPECT_EQ(tolerant.skipped.at("imu.csv: non-finite value"), 1);
  // `semloc run --dataset DIR --strict` reads the same way: the error, nothing written.
  harness::RunArgs run;
  run.scenario = (root_ / "room.yaml").string();
  run.output_dir = (root_ / "strict_run").string();
  run.dataset = dir.string();
  run.quiet = run.strict = true;
  EXPECT_THROW(harness::RunPipelineCommand(run), InputError);
  EXPECT_FALSE(fs::exists(root_ / "strict_run"));
}

TEST_F(DatasetTest, TimeGoingBackwardsIsAnErrorOrASkippedSample) {
  const fs::path dir = Damaged("imu.csv", 10, "0.001000,0,0,0,0,0,9.81");
  EXPECT_THROW(ReadAll(dir, {.strict = true}), InputError);
  EXPECT_EQ(ReadAll(dir).skipped.at("imu.csv: time does not increase"), 1);
  const fs::path frames = Damaged("frames.csv", 5, "3,0.010000");
  try {
    DatasetReader r(frames.string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frames.csv:5: column 't': time does not increase"), std::string::npos)
        << e.what();
  }
}

TEST_F(DatasetTest, AHugeTimestampIsOneSkippedSampleNotTheEndOfTheStream) {
  // IMU row 10 stamped 1e300: that sample is skipped and counted, the rest are kept.
  const fs::path dir = Damaged("imu.csv", 10, "1e300,0,0,0,0,0,9.81");
  DatasetReader damaged(dir.string()), clean((root_ / "a").string());
  long kept = 0, all = 0;
  for (SensorFrame f; damaged.Next(&f);) kept += static_cast<long>(f.imu.size());
  for (SensorFrame f; clean.Next(&f);) all += static_cast<long>(f.imu.size());
  EXPECT_EQ(damaged.glitches().skipped.at("imu.csv: time more than 1 s after the last frame"), 1);
  EXPECT_EQ(damaged.glitches().Total(), 1);
  EXPECT_EQ(kept, all - 1);
  EXPECT_THROW(ReadAll(dir, {.strict = true}), InputError);
}

TEST_F(DatasetTest, ALaserFrameGoingBackwardsIsAnError) {
  // laser.csv's 5th line (its 4th scan) moved to frame 0, before the scans above it.
  std::stringstream in(Slurp(root_ / "a" / "laser.csv"));
  std::string row;
  for (int k = 1; k <= 5; ++k) std::getline(in, row);
  const fs::path dir = Damaged("laser.csv", 5, "0" + row.substr(row.find(',')));
  try {
    ReadAll(dir);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("laser.csv:5: column 'frame': frames go backwards"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace semloc

namespace semloc {
namespace {

// The pipeline: same seed and options give the same estimates byte for byte, and a
// recorded dataset replays through the same pipeline.
TEST(RunCommand, DeterministicAndReplaysARecordedDataset) {
  const fs::path root = fs::temp_directory_path() / ("semloc_run_test_" + std::to_string(::getpid()));
  fs::remove_all(root);
  fs::create_directories(root);
  std::ofstream(root / "room.yaml") << testing::RoomScenarioYaml();
  const std::string scenario = (root / "room.yaml").string();
  const std::vector<std::string> set = {"localization.filter.particles=500"};
  ASSERT_EQ(harness::RunPipelineCommand({scenario, (root / "a").string(), set, "", false, true}), 0);
  ASSERT_EQ(harness::RunPipelineCommand({scenario, (root / "b").string(), set, "", false, true}), 0);
  // Simulating the streams the pipeline does not read (the room's laser) changes no byte.
  harness::RunArgs all{scenario, (root / "all").string(), set, "", false, true};
  all.simulate_all = true;
  ASSERT_EQ(harness::RunPipelineCommand(all), 0);
  // Nor does reading the frames on the pipeline's own thread instead of ahead on another.
  harness::RunArgs serial{scenario, (root / "serial").string(), set, "", false, true};
  serial.read_ahead = false;
  ASSERT_EQ(harness::RunPipelineCommand(serial), 0);
  for (const char* f : {"estimate.tum", "groundtruth.tum", "errors.csv", "trajectory.png", "errors.png"}) {
    EXPECT_EQ(Slurp(root / "a" / f), Slurp(root / "b" / f)) << f;
    EXPECT_EQ(Slurp(root / "a" / f), Slurp(root / "all" / f)) << f;
    EXPECT_EQ(Slurp(root / "a" / f), Slurp(root / "serial" / f)) << f;
  }
  harness::SimArgs sim;
  sim.scenario = scenario;
  sim.output_dir = (root / "data").string();
  sim.quiet = true;
  ASSERT_EQ(harness::RunSimCommand(sim), 0);
  ASSERT_EQ(harness::RunPipelineCommand({scenario, (root / "replay").string(), set, (root / "data").string(), false, true}), 0);
  EXPECT_EQ(Slurp(root / "replay" / "groundtruth.tum"), Slurp(root / "a" / "groundtruth.tum"));
  EXPECT_TRUE(fs::exists(root / "replay" / "metrics.json"));
  fs::remove_all(root);
}

// Resection seeds the semantic filter at its first frame (global initialisation), and the
// run reports it; the same bytes with read-ahead or without.
TEST(RunCommand, ResectionSeedsTheFilterAtTheStartAndIsDeterministic) {
  const fs::path root = testing::FreshTempDir("semloc_resection_run_test");
  std::ofstream(root / "room.yaml") << testing::RoomScenarioYaml();
  const std::string scenario = (root / "room.yaml").string();
  const std::vector<std::string> set = {"localization.resection.enabled=true", "localization.filter.particles=500"};
  ASSERT_EQ(harness::RunPipelineCommand({scenario, (root / "a").string(), set, "", false, true}), 0);
  harness::RunArgs serial{scenario, (root / "b").string(), set, "", false, true};
  serial.read_ahead = false;
  ASSERT_EQ(harness::RunPipelineCommand(serial), 0);
  EXPECT_EQ(Slurp(root / "a" / "estimate.tum"), Slurp(root / "b" / "estimate.tum"));
  const nlohmann::json m = nlohmann::json::parse(Slurp(root / "a" / "metrics.json"));
  ASSERT_FALSE(m["relocalizations_s"].empty());
  EXPECT_LT(m["relocalizations_s"][0].get<double>(), 0.5);  // the first frame with three bearings
  ASSERT_TRUE(m["convergence_time_s"].is_number());
  EXPECT_LT(m["convergence_time_s"].get<double>(), 1.0);
  EXPECT_TRUE(m["stages_ms"].contains("mcl_resection"));
  fs::remove_all(root);
}

// method: fused reads the camera and the laser, weighs one cloud by both, and gives the
// same bytes for any thread count and when replayed from its recording.
TEST(RunCommand, FusedMethodReadsBothSensorsWithTheSameBytesForAnyThreadCount) {
  const fs::path root = testing::FreshTempDir("semloc_fused_run_test");
  std::ofstream(root / "room.yaml") << testing::RoomScenarioYaml();
  const std::string scenario = (root / "room.yaml").string();
  const std::vector<std::string> set = {"localization.method=fused", "localization.filter.particles=500"};
  std::vector<std::string> threads = set;
  threads.push_back("localization.filter.threads=2");
  ASSERT_EQ(harness::RunPipelineCommand({scenario, (root / "a").string(), set, "", false, true}), 0);
  ASSERT_EQ(harness::RunPipelineCommand({scenario, (root / "b").string(), threads, "", false, true}), 0);
  for (const char* f : {"estimate.tum", "errors.csv"}) EXPECT_EQ(Slurp(root / "a" / f), Slurp(root / "b" / f)) << f;
  const nlohmann::json m = nlohmann::json::parse(Slurp(root / "a" / "metrics.json"));
  EXPECT_EQ(m["method"], "fused");
  EXPECT_EQ(m["features"], "synthetic");
  EXPECT_TRUE(m["stages_ms"].contains("laser_update") && m["stages_ms"].contains("mcl_update")) << m["stages_ms"].dump();
  EXPECT_NE(m["pcrlb"].get<std::string>().find("fused"), std::string::npos);
  fs::remove_all(root);
}

}  // namespace
}  // namespace semloc
