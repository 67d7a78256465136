// The simulator produces only the streams it is asked for, and a stream it produces has
// the same values, to the bit, whichever others are produced beside it.
#include "sim/simulator.h"

#include <gtest/gtest.h>

#include <opencv2/core.hpp>

#include "sim/world/scenario.h"
#include "test_util.h"

namespace semloc::sim {
namespace {

// The room with every sensor, rendered images, and a false-positive burst overlapping a
// laser occlusion (their random draws used to share one stream).
Scenario Room() {
  return ParseScenario(testing::RoomScenarioYaml(), "room.yaml",
                       {"sensors.images={width: 128, height: 64}",
                        "faults=[{type: laser_occlusion, t: 0.5, duration: 3, fraction: 0.3}, "
                        "{type: false_positives, t: 1, duration: 2, rate: 3}]"});
}

std::vector<SensorFrame> Frames(const Scenario& s, const SensorStreams& produce) {
  Simulator sim(s, produce);
  std::vector<SensorFrame> out;
  for (SensorFrame f; sim.Next(&f);) out.push_back(std::move(f));
  return out;
}

SensorStreams Only(bool SensorStreams::*stream) {
  SensorStreams s{false, false, false, false, false, false};
  s.*stream = true;
  return s;
}

TEST(SimulatorStreams, EachStreamIsTheSameWhicheverOthersAreSimulated) {
  const Scenario s = Room();
  ASSERT_EQ(EnabledStreams(s), SensorStreams{});
  const auto all = Frames(s, {});
  ASSERT_GT(all.size(), 80u);
  for (bool SensorStreams::*stream : {&SensorStreams::detections, &SensorStreams::features, &SensorStreams::images,
                                      &SensorStreams::imu, &SensorStreams::odometry, &SensorStreams::laser}) {
    const SensorStreams only = Only(stream);
    SCOPED_TRACE(only.Describe());
    const auto one = Frames(s, only);
    ASSERT_EQ(one.size(), all.size());  // the frame clock stays the camera's
    long values = 0;
    for (size_t i = 0; i < all.size(); ++i) {
      const SensorFrame &a = all[i], &b = one[i];
      ASSERT_EQ(a.t, b.t);
      EXPECT_TRUE(only.imu || b.imu.empty());
      EXPECT_TRUE(only.odometry || b.odom.empty());
      EXPECT_TRUE(only.laser || !b.scan.has_value());
      EXPECT_EQ(b.camera.has_value(), only.detections || only.features || only.images);
      if (only.imu) {
        ASSERT_EQ(a.imu.size(), b.imu.size());
        for (size_t k = 0; k < a.imu.size(); ++k, ++values) {
          EXPECT_EQ(a.imu[k].t, b.imu[k].t);
          EXPECT_EQ(a.imu[k].gyro_rad_s, b.imu[k].gyro_rad_s);
          EXPECT_EQ(a.imu[k].accel_m_s2, b.imu[k].accel_m_s2);
        }
      }
      if (only.odometry) {
        ASSERT_EQ(a.odom.size(), b.odom.size());
        for (size_t k = 0; k < a.odom.size(); ++k, ++values) {
          EXPECT_EQ(a.odom[k].t, b.odom[k].t);
          EXPECT_EQ(a.odom[k].x, b.odom[k].x);
          EXPECT_EQ(a.odom[k].y, b.odom[k].y);
          EXPECT_EQ(a.odom[k].theta, b.odom[k].theta);
        }
      }
      if (only.laser) {
        ASSERT_EQ(a.scan.has_value(), b.scan.has_value());
        if (a.scan) {
          EXPECT_EQ(a.scan->ranges, b.scan->ranges);
          values += static_cast<long>(a.scan->ranges.size());
        }
      }
      if (!b.camera) continue;
      const CameraFrame &ca = *a.camera, &cb = *b.camera;
      EXPECT_EQ(cb.detections.empty() || only.detections, true);
      EXPECT_EQ(cb.features.empty() || only.features, true);
      if (only.detections) {
        ASSERT_EQ(ca.detections.size(), cb.detections.size());
        for (size_t k = 0; k < ca.detections.size(); ++k, ++values) {
          const Detection &x = ca.detections[k], &y = cb.detections[k];
          EXPECT_EQ(x.class_name, y.class_name);
          EXPECT_EQ(x.u, y.u);
          EXPECT_EQ(x.v, y.v);
          EXPECT_EQ(x.w, y.w);
          EXPECT_EQ(x.h, y.h);
          EXPECT_EQ(x.score, y.score);
        }
      }
      if (only.features) {
        ASSERT_EQ(ca.features.size(), cb.features.size());
        for (size_t k = 0; k < ca.features.size(); ++k, ++values) {
          EXPECT_EQ(ca.features[k].id, cb.features[k].id);
          EXPECT_EQ(ca.features[k].u, cb.features[k].u);
          EXPECT_EQ(ca.features[k].v, cb.features[k].v);
        }
      }
      if (only.images) {
        ASSERT_FALSE(cb.image.empty());
        EXPECT_EQ(cv::norm(ca.image, cb.image, cv::NORM_INF), 0.0);
        ++values;
      } else {
        EXPECT_TRUE(cb.image.empty());
      }
    }
    EXPECT_GT(values, 0);
  }
}

TEST(SimulatorStreams, MetaDescribesOnlyWhatIsProduced) {
  const Scenario s = Room();
  SensorStreams laser_only{false, false, false, false, true, true};
  const DatasetMeta m = Simulator(s, laser_only).Meta();
  EXPECT_FALSE(m.camera.has_value());
  EXPECT_FALSE(m.imu);
  EXPECT_TRUE(m.odometry);
  EXPECT_TRUE(m.laser.has_value());
  EXPECT_EQ(Simulator(s, laser_only).produced().Describe(), "odometry, laser");
  EXPECT_EQ(EnabledStreams(s).Without(laser_only).Describe(), "detections, feature points, images, imu");
}

}  // namespace
}  // namespace semloc::sim
