// ROS 1 bags: a simulated run exported and re-imported is the same dataset and replays
// to the same metrics; bags written by the same ROS library the way real drivers write
// them (a chain of tf frames, NaN and +Inf ranges, stamps left at 0, time going back)
// import as documented, with what was fixed counted; and a missing topic, a wrong type
// and a truncated bag are clear errors.
#include "core/rosbag/rosbag_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bench/harness/commands.h"
#include "bench/harness/maps.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/rosbag/ros1_bag.h"
#include "test_util.h"

namespace semloc {
namespace {
namespace fs = std::filesystem;

using testing::Slurp;

// metrics.json without the timing fields (the only ones that differ between runs).
nlohmann::json Untimed(const fs::path& p) {
  nlohmann::json j = nlohmann::json::parse(Slurp(p));
  for (const char* k : {"realtime_factor", "frames_per_second", "stages_ms"}) j.erase(k);
  return j;
}


TEST(Rosbag, ASimulatedRunExportedAndReimportedReplaysToTheSameMetrics) {
  const fs::path root = testing::FreshTempDir("semloc_rosbag_roundtrip");
  // The room with its IMU, odometry and laser (no camera: a bag carries no detections),
  // and the laser method.
  std::string yaml = testing::Replace(testing::RoomScenarioYaml(), "  camera: {rate: 15, width: 960, height: 480}\n", "");
  yaml = testing::Replace(yaml, "  features: {}\n", "");
  std::ofstream(root / "room.yaml") << yaml;
  const std::string scenario = (root / "room.yaml").string();
  const std::vector<std::string> set = {"localization.method=laser", "localization.filter.particles=300"};
  harness::SimArgs sim{scenario, (root / "data").string(), {}, false, true};
  ASSERT_EQ(harness::RunSimCommand(sim), 0);
  // A mounting (a fiction for these scans, which is no matter to the round trip), as an
  // importer writes it.
  {
    nlohmann::json meta = nlohmann::json::parse(Slurp(root / "data" / "meta.json"));
    meta["laser"]["mount"] = {0.2, -0.05, 5 * kPi / 180};
    std::ofstream(root / "data" / "meta.json", std::ios::trunc) << meta.dump(1) << "\n";
  }
  harness::ExportRosbagArgs out;
  out.dataset = (root / "data").string();
  out.output = (root / "run.bag").string();
  out.quiet = true;
  ASSERT_EQ(harness::RunExportRosbag(out), 0);
  harness::ImportRosbagArgs in;
  in.bag = out.output;
  in.output = (root / "back").string();
  in.quiet = true;
  ASSERT_EQ(harness::RunImportRosbag(in), 0);
  // The same dataset, file for file (map.json aside: a bag carries no floor plan).
  for (const char* f : {"meta.json", "frames.csv", "laser.csv", "odometry.csv", "imu.csv", "groundtruth.tum"}) {
    EXPECT_EQ(Slurp(root / "data" / f), Slurp(root / "back" / f)) << f;
  }
  ASSERT_EQ(harness::RunPipelineCommand({scenario, (root / "a").string(), set, (root / "data").string(), false, true}), 0);
  ASSERT_EQ(harness::RunPipelineCommand({scenario, (root / "b").string(), set, (root / "back").string(), false, true}), 0);
  EXPECT_EQ(Untimed(root / "a" / "metrics.json"), Untimed(root / "b" / "metrics.json"));
  for (const char* f : {"estimate.tum", "errors.csv", "estimate_covariance.csv"}) {
    EXPECT_EQ(Slurp(root / "a" / f), Slurp(root / "b" / f)) << f;
  }
  fs::remove_all(root);
}

// A bag as a real robot records it: odometry of base_footprint, a laser in laser_front
// reached through base_link, no ground truth.
void WriteDriverBag(const fs::path& path, bool zero_stamps) {
  ros1::Writer bag(path.string());
  bag.Write("/tf_static", 1.0,
            std::vector<ros1::Transform>{{"base_footprint", "base_link", 0.1, 0, 0, 0, 0, 0, 1},
                                         {"base_link", "laser_front", 0.2, 0.05, 0.3, 0, 0, std::sin(kPi / 4),
                                          std::cos(kPi / 4)}});
  for (int k = 0; k < 5; ++k) {
    const double t = 10 + 0.1 * k;
    ros1::Scan s{{zero_stamps ? 0.0 : t, t}, "laser_front", -kPi / 2, kPi / 2, 0.1f, 20.0f, {1.0f, 2.0f, 3.0f}};
    if (k == 1) s.ranges[0] = NAN;
    if (k == 2) s.ranges[1] = INFINITY;
    bag.Write("/scan", s);
    // Odometry at 20 Hz; its 4th message goes back in time.
    for (int j = 0; j < 2; ++j) {
      const double to = k == 1 && j == 1 ? t - 0.2 : t + 0.05 * j;
      bag.Write("/odom", ros1::Pose{{to, t + 0.05 * j}, "odom", "base_footprint", 0.1 * k, 0, 0, 0, 0, 0, 1});
    }
  }
  bag.Close();
}

TEST(Rosbag, ADriversBagImportsWithItsMountingAndItsQuirksCounted) {
  const fs::path root = testing::FreshTempDir("semloc_rosbag_driver");
  WriteDriverBag(root / "driver.bag", false);
  const RosbagImport in = ReadRosbag((root / "driver.bag").string(), RosbagTopics{});
  EXPECT_EQ(in.meta.scenario, "rosbag:driver.bag");
  EXPECT_EQ(in.base_frame, "base_footprint");
  EXPECT_EQ(in.laser_frame, "laser_front");
  // base_footprint -> base_link (0.1, 0) -> laser_front (0.2, 0.05, 90 degrees).
  const LaserInfo& l = *in.meta.laser;
  EXPECT_NEAR(l.mount_x, 0.3, 1e-12);
  EXPECT_NEAR(l.mount_y, 0.05, 1e-12);
  EXPECT_NEAR(l.mount_yaw, kPi / 2, 1e-12);
  EXPECT_EQ(in.mount_rule, "tf base_footprint -> laser_front");
  EXPECT_EQ(l.beams, 3);
  EXPECT_FLOAT_EQ(static_cast<float>(l.angle_increment), static_cast<float>(kPi / 2));
  // One frame per scan; no ground truth.
  ASSERT_EQ(in.frames.size(), 5u);
  EXPECT_TRUE(in.truth.empty());
  EXPECT_DOUBLE_EQ(in.frames[3].t, 10.3);
  // NaN: no return, counted; +Inf: REP 117's no return, not a quirk.
  EXPECT_EQ(in.frames[1].scan->ranges[0], 20.0f);
  EXPECT_EQ(in.frames[2].scan->ranges[1], 20.0f);
  EXPECT_EQ(in.frames[2].scan->mount_x, l.mount_x);
  EXPECT_EQ(in.skipped.at("/scan: NaN range read as no return"), 1);
  // The odometry sample that went back in time is skipped and counted; the other 9 kept.
  EXPECT_EQ(in.skipped.at("/odom: time does not increase"), 1);
  long odom = 0;
  for (const SensorFrame& f : in.frames) odom += static_cast<long>(f.odom.size());
  EXPECT_EQ(odom, 9);
  EXPECT_EQ(in.messages.at("/odom"), 10);
  // Strict: a quirk is an error naming the topic and message.
  EXPECT_NE(testing::InputErrorOf([&] { ReadRosbag((root / "driver.bag").string(), RosbagTopics{}, true); })
                .find("/odom: message 3: time does not increase"),
            std::string::npos);
  // A driver that never set header.stamp: the record times, counted.
  WriteDriverBag(root / "zero.bag", true);
  const RosbagImport zero = ReadRosbag((root / "zero.bag").string(), RosbagTopics{});
  ASSERT_EQ(zero.frames.size(), 5u);
  EXPECT_DOUBLE_EQ(zero.frames[4].t, 10.4);
  EXPECT_EQ(zero.skipped.at("/scan: every header.stamp 0: the bag's record times used"), 5);
  fs::remove_all(root);
}

TEST(Rosbag, AMissingTopicAWrongTypeAndATruncatedBagAreClearErrors) {
  const fs::path root = testing::FreshTempDir("semloc_rosbag_errors");
  WriteDriverBag(root / "driver.bag", false);
  const std::string bag = (root / "driver.bag").string();
  RosbagTopics topics;
  topics.scan = "/base_scan";
  const std::string missing = testing::InputErrorOf([&] { ReadRosbag(bag, topics); });
  EXPECT_NE(missing.find("topic /base_scan: not in the bag (choose another with --scan)"), std::string::npos) << missing;
  EXPECT_NE(missing.find("/scan (sensor_msgs/LaserScan)"), std::string::npos) << missing;  // what it has
  topics = {};
  topics.odom = "/scan";
  EXPECT_NE(testing::InputErrorOf([&] { ReadRosbag(bag, topics); }).find("topic /scan: expected nav_msgs/Odometry, found sensor_msgs/LaserScan"),
            std::string::npos);
  // Cut off in the middle: rosbag's own error, under the file's name.
  const std::string whole = Slurp(bag);
  std::ofstream(root / "cut.bag", std::ios::binary) << whole.substr(0, whole.size() / 2);
  const std::string cut = testing::InputErrorOf([&] { ReadRosbag((root / "cut.bag").string(), RosbagTopics{}); });
  EXPECT_EQ(cut.rfind((root / "cut.bag").string() + ": cannot read the bag", 0), 0u) << cut;
  EXPECT_NE(testing::InputErrorOf([&] { ReadRosbag((root / "none.bag").string(), RosbagTopics{}); }).find("no such bag file"),
            std::string::npos);
  // A failed export leaves an existing bag as it was.
  EXPECT_NE(testing::InputErrorOf([&] { WriteRosbag((root / "no_dataset").string(), bag, RosbagTopics{}); }), "");
  EXPECT_EQ(Slurp(bag), whole);
  EXPECT_FALSE(fs::exists(bag + ".partial"));
  fs::remove_all(root);
}

}  // namespace
}  // namespace semloc
