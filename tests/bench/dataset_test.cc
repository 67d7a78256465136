// The recorded dataset: byte-identical for a seed, read back through FrameSource, and
// damaged files rejected (or glitches skipped and counted) with file and line.
#include "core/dataset.h"
#include "core/output_files.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "bench/harness/commands.h"
#include "core/columnar.h"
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
    // The output marker records when it was written (core/output_files.h): not data.
    if (relative == kOutputMarker) continue;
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
  DatasetReader strict(dir.string(), ReadOptions{.strict = true, .streams = {}});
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
    ReadAll(dir, {.strict = true, .streams = {}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("imu.csv:10: non-finite value"), std::string::npos) << e.what();
  }
  const GlitchCounts tolerant = ReadAll(dir);
  EXPECT_EQ(tolerant.Total(), 1);
  EXPECT_EQ(tolerant.skipped.at("imu.csv: non-finite value"), 1);
  // `semloc run --dataset DIR --strict` reads the same way: the error, nothing written
  // (with the IMU as its motion model: a replay reads only the streams its method does).
  harness::RunArgs run;
  run.scenario = (root_ / "room.yaml").string();
  run.output_dir = (root_ / "strict_run").string();
  run.dataset = dir.string();
  run.overrides = {"localization.filter.semantic.use_odometry=false"};
  run.quiet = run.strict = true;
  EXPECT_THROW(harness::RunPipelineCommand(run), InputError);
  EXPECT_FALSE(fs::exists(root_ / "strict_run"));
}

TEST_F(DatasetTest, TimeGoingBackwardsIsAnErrorOrASkippedSample) {
  const fs::path dir = Damaged("imu.csv", 10, "0.001000,0,0,0,0,0,9.81");
  EXPECT_THROW(ReadAll(dir, {.strict = true, .streams = {}}), InputError);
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
  EXPECT_THROW(ReadAll(dir, {.strict = true, .streams = {}}), InputError);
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

namespace semloc {
namespace {

// Every field of two replays, exactly.
void ExpectSameFrames(const fs::path& a, const fs::path& b) {
  DatasetReader ra(a.string()), rb(b.string());
  ASSERT_EQ(ra.size(), rb.size());
  SensorFrame fa, fb;
  long samples = 0;
  while (ra.Next(&fa)) {
    ASSERT_TRUE(rb.Next(&fb));
    ASSERT_EQ(fa.index, fb.index);
    ASSERT_EQ(fa.t, fb.t);
    ASSERT_EQ(fa.imu.size(), fb.imu.size()) << fa.index;
    for (size_t i = 0; i < fa.imu.size(); ++i) {
      ASSERT_EQ(fa.imu[i].t, fb.imu[i].t);
      ASSERT_EQ(fa.imu[i].gyro_rad_s, fb.imu[i].gyro_rad_s);
      ASSERT_EQ(fa.imu[i].accel_m_s2, fb.imu[i].accel_m_s2);
    }
    ASSERT_EQ(fa.odom.size(), fb.odom.size());
    for (size_t i = 0; i < fa.odom.size(); ++i) {
      ASSERT_EQ(fa.odom[i].t, fb.odom[i].t);
      ASSERT_EQ(fa.odom[i].x, fb.odom[i].x);
      ASSERT_EQ(fa.odom[i].y, fb.odom[i].y);
      ASSERT_EQ(fa.odom[i].theta, fb.odom[i].theta);
    }
    ASSERT_EQ(fa.scan.has_value(), fb.scan.has_value());
    if (fa.scan) {
      ASSERT_EQ(fa.scan->t, fb.scan->t);
      ASSERT_EQ(fa.scan->ranges, fb.scan->ranges);
    }
    ASSERT_EQ(fa.camera.has_value(), fb.camera.has_value());
    if (fa.camera) {
      const CameraFrame &ca = *fa.camera, &cb = *fb.camera;
      ASSERT_EQ(ca.detections.size(), cb.detections.size());
      for (size_t i = 0; i < ca.detections.size(); ++i) {
        ASSERT_EQ(ca.detections[i].class_name, cb.detections[i].class_name);
        ASSERT_EQ(ca.detections[i].u, cb.detections[i].u);
        ASSERT_EQ(ca.detections[i].v, cb.detections[i].v);
        ASSERT_EQ(ca.detections[i].w, cb.detections[i].w);
        ASSERT_EQ(ca.detections[i].h, cb.detections[i].h);
        ASSERT_EQ(ca.detections[i].score, cb.detections[i].score);
      }
      ASSERT_EQ(ca.features.size(), cb.features.size());
      for (size_t i = 0; i < ca.features.size(); ++i) {
        ASSERT_EQ(ca.features[i].id, cb.features[i].id);
        ASSERT_EQ(ca.features[i].u, cb.features[i].u);
        ASSERT_EQ(ca.features[i].v, cb.features[i].v);
        ASSERT_EQ(ca.features[i].bearing, cb.features[i].bearing) << fa.index << " feature " << i;
      }
      samples += static_cast<long>(ca.features.size());
    }
    samples += static_cast<long>(fa.imu.size() + fa.odom.size());
  }
  EXPECT_FALSE(rb.Next(&fb));
  EXPECT_GT(samples, 0);
}

// sensors.bin holds the values of the CSV text to the digit: the frames read back the
// same, field for field, and a replay of either gives the same bytes.
TEST(BinaryDataset, ReplaysTheSameFramesAndBytesAsCsv) {
  const fs::path root = testing::FreshTempDir("semloc_binary_dataset_test");
  std::ofstream(root / "room.yaml") << testing::RoomScenarioYaml();
  const std::string scenario = (root / "room.yaml").string();
  for (const auto& [name, format] : {std::pair{"csv", DatasetMeta::Storage::kCsv}, {"bin", DatasetMeta::Storage::kBinary},
                                     {"bin2", DatasetMeta::Storage::kBinary}}) {
    harness::SimArgs sim;
    sim.scenario = scenario;
    sim.output_dir = (root / name).string();
    sim.quiet = true;
    sim.format = format;
    ASSERT_EQ(harness::RunSimCommand(sim), 0);
  }
  EXPECT_TRUE(fs::exists(root / "bin" / "sensors.bin"));
  EXPECT_EQ(Slurp(root / "bin" / "sensors.bin"), Slurp(root / "bin2" / "sensors.bin"));  // the same seed, the same bytes
  for (const char* csv : {"frames.csv", "imu.csv", "odometry.csv", "detections.csv", "features.csv", "laser.csv"}) {
    EXPECT_TRUE(fs::exists(root / "csv" / csv)) << csv;
    EXPECT_FALSE(fs::exists(root / "bin" / csv)) << csv;
  }
  for (const char* same : {"groundtruth.tum", "events.csv", "map.json"}) {
    EXPECT_EQ(Slurp(root / "csv" / same), Slurp(root / "bin" / same)) << same;
  }
  EXPECT_EQ(nlohmann::json::parse(Slurp(root / "bin" / "meta.json"))["storage"], "binary");
  EXPECT_FALSE(nlohmann::json::parse(Slurp(root / "csv" / "meta.json")).contains("storage"));
  ExpectSameFrames(root / "csv", root / "bin");
  const std::vector<std::string> set = {"localization.filter.particles=500"};
  for (const char* name : {"csv", "bin"}) {
    ASSERT_EQ(harness::RunPipelineCommand(
                  {scenario, (root / (std::string("run_") + name)).string(), set, (root / name).string(), false, true}),
              0);
  }
  for (const char* f : {"estimate.tum", "groundtruth.tum", "errors.csv"}) {
    EXPECT_EQ(Slurp(root / "run_csv" / f), Slurp(root / "run_bin" / f)) << f;
  }
  // The laser method reads the scans and the odometry.
  const std::vector<std::string> laser = {"localization.method=laser", "localization.filter.particles=500"};
  for (const char* name : {"csv", "bin"}) {
    ASSERT_EQ(harness::RunPipelineCommand(
                  {scenario, (root / (std::string("laser_") + name)).string(), laser, (root / name).string(), false, true}),
              0);
  }
  EXPECT_EQ(Slurp(root / "laser_csv" / "estimate.tum"), Slurp(root / "laser_bin" / "estimate.tum"));
  fs::remove_all(root);
}

// A recording with the damage real devices produce, written both ways: the same samples
// are skipped and counted (strict: the same rows are errors), and the rest read the same.
TEST(BinaryDataset, DamagedSamplesAreSkippedAndCountedAsInCsv) {
  const fs::path root = testing::FreshTempDir("semloc_binary_damage_test");
  DatasetMeta meta;
  meta.scenario = "damaged", meta.seed = 1, meta.duration_s = 2;
  meta.camera = EquirectCamera{640, 320};
  meta.laser = LaserInfo{-1.5, 0.1, 0.05, 10.0, 31};
  meta.imu = meta.odometry = true;
  meta.classes = {"door", "board"};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const auto& [name, format] : {std::pair{"csv", DatasetMeta::Storage::kCsv}, {"bin", DatasetMeta::Storage::kBinary}}) {
    meta.storage = format;
    DatasetWriter writer(meta, FloorPlan{}, (root / name).string());
    for (int k = 0; k < 20; ++k) {
      SensorFrame f;
      f.index = k, f.t = 0.1 * k;
      for (int i = 0; i < 5; ++i) {
        ImuSample s;
        s.t = f.t - 0.08 + 0.02 * i;
        s.gyro_rad_s = {0.01 * i, -0.002, 1e-5 * k};
        s.accel_m_s2 = {0.1, -0.2, 9.81};
        if (k == 3 && i == 2) s.gyro_rad_s.y() = nan;  // non-finite
        if (k == 5 && i == 1) s.t = 0.01;              // time going backwards
        if (k == 6 && i == 0) s.t = 1e300;             // far after the end
        f.imu.push_back(s);
      }
      f.odom.push_back({f.t, 0.1 * k, k == 8 ? nan : 0.0, -0.0});
      f.camera.emplace();
      f.camera->camera = *meta.camera;
      f.camera->detections.push_back({k == 9 ? "sofa" : "door", 100.5 + k, 160.25, 20, 40, 0.9});  // sofa: unknown
      f.camera->detections.push_back({"board", k == 10 ? nan : 300.0, 150.0, 30, 20, 0.75});
      for (int i = 0; i < 4; ++i) {
        FeatureObservation o;
        o.id = 100 * k + i;
        o.u = 10.0 + 150.0 * i + 0.001 * k, o.v = 40.0 + 60.0 * i;
        o.bearing = f.camera->camera.DirectionFromPixel(o.u, o.v);
        if (k == 11 && i == 3) o.u = nan;
        if (k == 12 && i == 0) o.bearing = {0.6, 0.8, 0};  // not its pixel's direction: stored as it is
        f.camera->features.push_back(o);
      }
      if (k % 2 == 0) {
        LaserScan scan;
        scan.t = f.t;
        scan.ranges.assign(31, 2.5f + 0.01f * static_cast<float>(k));
        if (k == 14) scan.ranges[4] = std::numeric_limits<float>::quiet_NaN();
        f.scan = scan;
      }
      writer.Add(f);
    }
    writer.Finish();
  }
  ExpectSameFrames(root / "csv", root / "bin");
  GlitchCounts csv = ReadAll(root / "csv"), bin = ReadAll(root / "bin");
  std::map<std::string, long> renamed;  // "imu (sensors.bin): ..." as "imu.csv: ..."
  for (const auto& [key, n] : bin.skipped) {
    const std::string stream = key.substr(0, key.find(" (sensors.bin)"));
    const std::string file = stream == "odometry" ? "odometry.csv" : stream + ".csv";
    renamed[file + key.substr(key.find(':'))] = n;
  }
  EXPECT_EQ(renamed, csv.skipped);
  EXPECT_EQ(csv.Total(), 8);  // NaN gyro, backwards, 1e300, NaN odometry, sofa, NaN box, NaN pixel, NaN range
  try {
    ReadAll(root / "bin", {.strict = true, .streams = {}});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.bin: imu row 18: non-finite value"), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace semloc

namespace semloc {
namespace {

// A sensors.bin made by hand, as a damaged or hostile file could be: a bearing's stored
// difference far out of range is an error naming the row, not an overflow.
TEST(BinaryDataset, AnOutOfRangeBearingDifferenceIsAnError) {
  const fs::path root = testing::FreshTempDir("semloc_binary_hostile_test");
  DatasetMeta meta;
  meta.scenario = "hostile", meta.seed = 1, meta.duration_s = 1;
  meta.camera = EquirectCamera{640, 320};
  meta.classes = {"door"};
  meta.storage = DatasetMeta::Storage::kBinary;
  {
    DatasetWriter writer(meta, FloorPlan{}, root.string());
    SensorFrame f;
    f.camera.emplace();
    f.camera->camera = *meta.camera;
    writer.Add(f);
    writer.Finish();
  }
  // The same streams, with one feature whose x difference is the largest int64.
  const ColumnType integer{ColumnType::kInt, 0}, f3{ColumnType::kFixed, 3}, f4{ColumnType::kFixed, 4},
      f6{ColumnType::kFixed, 6}, f7{ColumnType::kFixed, 7}, text{ColumnType::kString, 0};
  {
    ColumnarWriter w((root / "sensors.bin").string(),
                     {{"frames", {{"frame", integer}, {"t", f6}}},
                      {"detections", {{"frame", integer}, {"class", text}, {"u", f3}, {"v", f3}, {"w", f3},
                                      {"h", f3}, {"score", f4}}},
                      {"features", {{"frame", integer}, {"id", integer}, {"u", f3}, {"v", f3}, {"predicted", integer},
                                    {"dbx", integer}, {"dby", integer}, {"dbz", integer}, {"bx", f7}, {"by", f7},
                                    {"bz", f7}}}});
    w.Int(0, 0), w.Double(0, 0.0), w.EndRow(0);
    w.Int(2, 0), w.Int(2, 5), w.Double(2, 100.0), w.Double(2, 100.0), w.Int(2, 1);
    w.Int(2, std::numeric_limits<long long>::max()), w.Int(2, 0), w.Int(2, 0);
    w.Double(2, 0.0), w.Double(2, 0.5), w.Double(2, 0.5), w.EndRow(2);
    w.Finish();
  }
  try {
    ReadAll(root);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("sensors.bin: features row 1: column 'dbx': out of range"), std::string::npos)
        << e.what();
  }
  fs::remove_all(root);
}

}  // namespace
}  // namespace semloc
