// ROS 1 bags in and out, with Debian's rosbag_storage and message headers (ROS stays in
// this folder's .cc): `semloc import rosbag` turns a bag's sensor_msgs/LaserScan,
// nav_msgs/Odometry, sensor_msgs/Imu and tf (tf2_msgs/TFMessage) into semloc's dataset;
// `semloc export rosbag` writes a dataset as such a bag, for nav2 AMCL or Beluga users.
// docs/dataset-format.md "ROS 1 bags" has the topics, frames and the damaged-data policy.
#pragma once

#include <map>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "core/dataset.h"
#include "core/floor_plan.h"
#include "core/messages.h"

namespace semloc {

struct RosbagTopics {
  std::string scan = "/scan";           // sensor_msgs/LaserScan (required on import)
  std::string odom = "/odom";           // nav_msgs/Odometry (required on import)
  std::string imu = "/imu";             // sensor_msgs/Imu (optional)
  // nav_msgs/Odometry of the robot in the map frame: the dataset's ground truth and its
  // frame clock (one frame per message). Optional: without it, one frame per scan and
  // no ground truth.
  std::string truth = "/ground_truth";
  std::string tf = "/tf", tf_static = "/tf_static";  // tf2_msgs/TFMessage (optional)
  // std_msgs/String: the dataset's meta.json, which `semloc export rosbag` writes so that
  // a round trip restores what ROS messages cannot hold (the scenario's name and seed,
  // the beam geometry in double precision where LaserScan has float32).
  std::string meta = "/semloc/meta";
};

struct RosbagImport {
  DatasetMeta meta;
  std::vector<SensorFrame> frames;
  std::vector<GroundTruthPose> truth;                // empty without the truth topic
  std::vector<Eigen::Quaterniond> truth_orientation;  // per truth pose, as recorded
  // For the summary: messages read per topic; samples skipped (or fixed) by reason,
  // "topic: what" -> count.
  std::map<std::string, long> messages;
  std::map<std::string, long> skipped;
  std::string base_frame, laser_frame;
  std::string mount_rule;  // how meta.laser's mounting was decided
  std::string time_rule;   // which clock the samples' times come from
  std::string frame_rule;  // what the dataset's frames are
  std::string meta_rule;   // where the scenario name, seed and geometry come from
};

// Reads BAG. Throws InputError(bag, 0, what) for an unreadable or truncated bag, a
// required topic that is missing, a topic of the wrong message type, scans whose beam
// count or geometry changes, or (strict) any damaged sample.
RosbagImport ReadRosbag(const std::string& bag, const RosbagTopics& topics, bool strict = false);

struct RosbagExport {
  long scans = 0, odometry = 0, imu = 0, truth = 0;
};
// Writes the dataset in `dir` (its laser scans, odometry, IMU, ground truth, meta.json
// and the laser's mounting as /tf_static base_link -> laser) to BAG through a temporary
// name, so that a failed export leaves an existing BAG as it was.
RosbagExport WriteRosbag(const std::string& dir, const std::string& bag, const RosbagTopics& topics);

}  // namespace semloc
