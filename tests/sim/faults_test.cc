// Faults as scenario keys: what each does to the simulated streams, that a run without
// an active fault is unchanged to the bit, and that bad fault keys are errors.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "sim/simulator.h"
#include "sim/world/scenario.h"
#include "test_util.h"

namespace semloc::sim {
namespace {

std::vector<SensorFrame> Frames(const std::vector<std::string>& overrides) {
  const Scenario s = ParseScenario(testing::RoomScenarioYaml(), "room.yaml", overrides);
  Simulator sim(s);
  std::vector<SensorFrame> out;
  for (SensorFrame f; sim.Next(&f);) out.push_back(f);
  return out;
}

TEST(Faults, EachFaultChangesItsStreamOnlyWhileItLasts) {
  const auto plain = Frames({});
  // A fault after the end of the run draws nothing: every stream is the same.
  const auto late = Frames({"faults=[{type: laser_occlusion, t: 100, fraction: 0.5}, {type: false_positives, t: 100, rate: 3}]"});
  ASSERT_EQ(plain.size(), late.size());
  for (size_t i = 0; i < plain.size(); ++i) {
    EXPECT_EQ(plain[i].scan.has_value(), late[i].scan.has_value());
    if (plain[i].scan) {
      EXPECT_EQ(plain[i].scan->ranges, late[i].scan->ranges);
    }
    EXPECT_EQ(plain[i].camera->detections.size(), late[i].camera->detections.size());
  }
  const auto faulty = Frames({"faults=[{type: camera_blackout, t: 1, duration: 1}, "
                              "{type: imu_bias_step, t: 2, axis: gyro_z, size: 0.05}, "
                              "{type: false_positives, t: 3, duration: 1, rate: 4}, "
                              "{type: laser_occlusion, t: 4, duration: 1, fraction: 0.5}, "
                              "{type: odometry_slip, t: 5, duration: 1, scale: 0.5}]"});
  ASSERT_EQ(plain.size(), faulty.size());
  long extra_boxes = 0, shorter = 0, beams = 0;
  for (size_t i = 0; i < plain.size(); ++i) {
    const double t = plain[i].t;
    const auto& a = plain[i];
    const auto& b = faulty[i];
    if (t >= 1 && t < 2) {
      EXPECT_TRUE(b.camera->detections.empty()) << t;  // black
      EXPECT_TRUE(b.camera->features.empty()) << t;
    } else if (t >= 3 && t < 4) {
      extra_boxes += static_cast<long>(b.camera->detections.size() - a.camera->detections.size());
    } else {
      EXPECT_EQ(a.camera->detections.size(), b.camera->detections.size()) << t;
    }
    for (size_t k = 0; k < a.imu.size(); ++k) {  // the bias from t = 2 on, to the end
      const double expected = a.imu[k].t >= 2 ? 0.05 : 0.0;
      EXPECT_NEAR(b.imu[k].gyro_rad_s.z() - a.imu[k].gyro_rad_s.z(), expected, 1e-12) << a.imu[k].t;
      EXPECT_EQ(b.imu[k].accel_m_s2, a.imu[k].accel_m_s2);
    }
    if (a.scan && t >= 4 && t < 5) {
      for (size_t k = 0; k < a.scan->ranges.size(); ++k) {
        EXPECT_LE(b.scan->ranges[k], a.scan->ranges[k]);  // a passer-by is nearer than the wall
        shorter += b.scan->ranges[k] < a.scan->ranges[k];
        ++beams;
      }
    } else if (a.scan) {
      EXPECT_EQ(a.scan->ranges, b.scan->ranges) << t;
    }
  }
  // Poisson(4) a frame for 15 frames; about half of the beams.
  EXPECT_GT(extra_boxes, 30);
  EXPECT_LT(extra_boxes, 95);
  EXPECT_NEAR(static_cast<double>(shorter) / beams, 0.5, 0.1);
  // Half the wheel motion while the wheels slip: over 5..6 s the odometry moves half as far.
  auto travelled = [](const std::vector<SensorFrame>& frames, double t0, double t1) {
    std::optional<OdomSample> first, last;
    for (const SensorFrame& f : frames)
      for (const OdomSample& o : f.odom)
        if (o.t >= t0 && o.t <= t1) {
          if (!first) first = o;
          last = o;
        }
    return std::hypot(last->x - first->x, last->y - first->y);
  };
  EXPECT_NEAR(travelled(faulty, 5.0, 5.9), 0.5 * travelled(plain, 5.0, 5.9), 0.05 * travelled(plain, 5.0, 5.9));
}

std::string ErrorOf(const std::string& fault) {
  try {
    ParseScenario(testing::RoomScenarioYaml(), "room.yaml", {"faults=[" + fault + "]"});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Faults, AMapChangeMovesTheObjectTheSensorsSeeNotTheMap) {
  const Scenario s = ParseScenario(testing::RoomScenarioYaml(), "room.yaml",
                                   {"faults=[{type: map_change, t: 0, object: 3, to: [6.0, 5.0, 0.5]}]"});
  const FloorPlan sensed = SensedWorld(s);
  EXPECT_DOUBLE_EQ(s.world.objects[3].x, 3.0);  // the map keeps the table where it was
  EXPECT_DOUBLE_EQ(sensed.objects[3].x, 6.0);
  EXPECT_DOUBLE_EQ(sensed.objects[3].y, 5.0);
  EXPECT_DOUBLE_EQ(sensed.objects[3].yaw, 0.5);
  // The camera sees the table at its new place: some frame's table box moves.
  const auto plain = Frames({});
  Simulator sim(s);
  long differ = 0;
  SensorFrame f;
  for (size_t i = 0; sim.Next(&f); ++i) {
    auto table_u = [](const SensorFrame& frame) {
      for (const Detection& d : frame.camera->detections)
        if (d.class_name == "table") return d.u;
      return -1.0;
    };
    differ += std::abs(table_u(f) - table_u(plain[i])) > 20;
  }
  EXPECT_GT(differ, 10);
  EXPECT_NE(ErrorOf("{type: map_change, t: 1, object: 3, to: [6, 5, 0]}").find("whole run"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: map_change, t: 0, object: 30, to: [6, 5, 0]}").find("faults[0].object"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: map_change, t: 0, object: 3, to: [60, 5, 0]}").find("outside every wall"), std::string::npos);
}

TEST(Faults, BadFaultKeysNameTheKey) {
  EXPECT_NE(ErrorOf("{type: meteor, t: 1}").find("faults[0].type"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: camera_blackout}").find("faults[0].t"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: imu_bias_step, t: 1, axis: gyro_w, size: 1}").find("faults[0].axis"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: laser_occlusion, t: 1}").find("faults[0].fraction"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: laser_occlusion, t: 1, fraction: 1.5}").find("faults[0].fraction"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: odometry_slip, t: 1, scale: 0}").find("faults[0].scale"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: camera_blackout, t: 1, duration: -2}").find("faults[0].duration"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: camera_blackout, t: 1, colour: red}").find("colour"), std::string::npos);
  EXPECT_NE(ErrorOf("{type: camera_blackout, t: 5}, {type: camera_blackout, t: 1}").find("must not decrease"),
            std::string::npos);
}

}  // namespace
}  // namespace semloc::sim
