#include "core/rosbag/rosbag_io.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "core/angles.h"
#include "core/csv.h"
#include "core/error.h"
#include "core/output_files.h"
#include "core/rosbag/ros1_bag.h"

namespace semloc {
namespace fs = std::filesystem;
namespace {

using ros1::kImu, ros1::kLaserScan, ros1::kOdometry, ros1::kString, ros1::kTf;

// Yaw of a quaternion: for a rotation about z alone 2 atan2(z, w), which gives back the
// angle a yaw-only quaternion was made from; else the z-y-x yaw.
double YawOf(double x, double y, double z, double w) {
  if (x == 0 && y == 0) return 2 * std::atan2(z, w);
  return std::atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z));
}

// A planar pose (x, y, yaw) of a tf transform.
struct Planar {
  double x = 0, y = 0, yaw = 0;
};
Planar Compose(const Planar& a, const Planar& b) {
  const double c = std::cos(a.yaw), s = std::sin(a.yaw);
  return {a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y, a.yaw + b.yaw};
}

// The samples of one topic to keep, with their times: header.stamp, or the record times
// when every stamp is zero (a driver that never set them); samples whose time does not
// increase are skipped and counted.
template <class T>
std::vector<std::pair<size_t, double>> Kept(const std::vector<T>& items, const std::string& topic, RosbagImport* out,
                                            bool strict, const std::string& bag) {
  const bool zero = items.size() > 1 && std::all_of(items.begin(), items.end(), [](const T& m) { return m.t.header == 0; });
  if (zero) out->skipped[topic + ": every header.stamp 0: the bag's record times used"] += static_cast<long>(items.size());
  std::vector<std::pair<size_t, double>> kept;
  double last = -INFINITY;
  for (size_t i = 0; i < items.size(); ++i) {
    const double t = zero ? items[i].t.record : items[i].t.header;
    if (!(t > last)) {
      if (strict) throw InputError(bag, 0, topic + ": message " + std::to_string(i) + ": time does not increase");
      ++out->skipped[topic + ": time does not increase"];
      continue;
    }
    last = t;
    kept.emplace_back(i, t);
  }
  return kept;
}

bool AllFinite(std::initializer_list<double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// The first frame at or after t (the dataset reader's rule); frames.size() when none.
size_t FrameAtOrAfter(const std::vector<SensorFrame>& frames, double t) {
  return static_cast<size_t>(
      std::lower_bound(frames.begin(), frames.end(), t, [](const SensorFrame& f, double v) { return f.t < v; }) -
      frames.begin());
}

}  // namespace

RosbagImport ReadRosbag(const std::string& path, const RosbagTopics& topics, bool strict) {
  if (!IsRegularFile(path)) throw InputError(path, 0, "no such bag file");
  RosbagImport out;
  ros1::Contents bag;
  try {
    const std::map<std::string, std::string> types = ros1::TopicTypes(path);
    auto listing = [&] {
      std::string s;
      for (const auto& [topic, type] : types) s += (s.empty() ? "" : ", ") + topic + " (" + type + ")";
      return s.empty() ? std::string("none") : s;
    };
    // The topic to read for a role: "" when it is optional and absent.
    auto topic_of = [&](const std::string& topic, const char* type, const char* required_option) -> std::string {
      if (topic.empty()) return "";
      const auto it = types.find(topic);
      if (it == types.end()) {
        if (!required_option) return "";
        throw InputError(path, 0, "topic " + topic + ": not in the bag (choose another with " + required_option +
                                      "); its topics: " + listing());
      }
      if (it->second != type) throw InputError(path, 0, "topic " + topic + ": expected " + type + ", found " + it->second);
      return topic;
    };
    const ros1::Topics read{topic_of(topics.scan, kLaserScan, "--scan"), topic_of(topics.odom, kOdometry, "--odom"),
                            topic_of(topics.imu, kImu, nullptr),         topic_of(topics.truth, kOdometry, nullptr),
                            topic_of(topics.tf, kTf, nullptr),           topic_of(topics.tf_static, kTf, nullptr),
                            topic_of(topics.meta, kString, nullptr)};
    bag = ros1::Read(path, read);
  } catch (const ros1::Error& e) {
    throw InputError(path, 0, e.what());
  }
  out.messages = bag.messages;
  if (bag.scans.empty()) throw InputError(path, 0, "topic " + topics.scan + ": no messages");
  if (bag.odom.empty()) throw InputError(path, 0, "topic " + topics.odom + ": no messages");
  const std::string& meta_text = bag.meta;

  // The dataset's meta: semloc's own when the bag was exported by semloc.
  DatasetMeta meta;
  std::optional<DatasetMeta> written;
  if (!meta_text.empty()) written = DatasetMetaFromJson(meta_text, path + ": topic " + topics.meta);
  meta.scenario = written ? written->scenario : "rosbag:" + fs::path(path).filename().string();
  meta.seed = written ? written->seed : 0;
  if (written) meta.classes = written->classes;
  meta.odometry = true;
  meta.imu = !bag.imu.empty();
  out.meta_rule = written ? "the bag's " + topics.meta + " (written by semloc export rosbag)" : "the bag's messages";

  // The laser: the first scan's geometry; later scans must agree with it.
  const ros1::Scan& first = bag.scans.front();
  LaserInfo laser{first.angle_min, first.angle_increment, first.range_min, first.range_max,
                  static_cast<int>(first.ranges.size())};
  if (laser.beams == 0) throw InputError(path, 0, "topic " + topics.scan + ": the first scan has no beams");
  if (!AllFinite({laser.angle_min, laser.angle_increment, laser.range_min, laser.range_max}) || !(laser.range_max > 0)) {
    throw InputError(path, 0, "topic " + topics.scan + ": the first scan's angles or ranges are not finite");
  }
  if (written && written->laser && written->laser->beams == laser.beams &&
      static_cast<float>(written->laser->angle_min) == first.angle_min &&
      static_cast<float>(written->laser->angle_increment) == first.angle_increment &&
      static_cast<float>(written->laser->range_min) == first.range_min &&
      static_cast<float>(written->laser->range_max) == first.range_max) {
    // The same geometry, in the double precision LaserScan's float32 fields lost.
    laser.angle_min = written->laser->angle_min, laser.angle_increment = written->laser->angle_increment;
    laser.range_min = written->laser->range_min, laser.range_max = written->laser->range_max;
  }

  // The laser's mounting: tf from the odometry's child frame to the scans' frame.
  out.laser_frame = first.frame_id;
  out.base_frame = bag.odom.front().child_frame_id.empty() ? "base_link" : bag.odom.front().child_frame_id;
  std::map<std::string, std::pair<std::string, Planar>> parent;  // child -> (parent, T_parent_child): the first seen
  for (const ros1::Transform& t : bag.transforms)
    if (!parent.count(t.child)) parent[t.child] = {t.parent, {t.x, t.y, YawOf(t.qx, t.qy, t.qz, t.qw)}};
  if (out.laser_frame.empty() || out.laser_frame == out.base_frame) {
    out.mount_rule = "the scans are in the robot's frame (" + out.base_frame + "): no offset";
  } else {
    Planar mount;  // T_frame_laser, walking up from the laser
    std::string at = out.laser_frame;
    std::set<std::string> seen;
    while (at != out.base_frame && parent.count(at) && seen.insert(at).second) {
      mount = Compose(parent[at].second, mount);
      at = parent[at].first;
    }
    if (at == out.base_frame) {
      laser.mount_x = mount.x, laser.mount_y = mount.y, laser.mount_yaw = WrapAngle(mount.yaw);
      if (written && written->laser && std::abs(written->laser->mount_x - mount.x) < 1e-9 &&
          std::abs(written->laser->mount_y - mount.y) < 1e-9 &&
          std::abs(AngleDiff(written->laser->mount_yaw, mount.yaw)) < 1e-9) {
        // The same mounting, as semloc wrote it (the quaternion's round trip rounds its yaw).
        laser.mount_x = written->laser->mount_x, laser.mount_y = written->laser->mount_y;
        laser.mount_yaw = written->laser->mount_yaw;
      }
      out.mount_rule = "tf " + out.base_frame + " -> " + out.laser_frame;
    } else {
      out.mount_rule = "NO tf from " + out.base_frame + " to " + out.laser_frame +
                       ": the laser is taken to be at the robot's origin";
    }
  }
  meta.laser = laser;

  // The frame clock: the ground truth's messages, else the scans.
  const auto scan_kept = Kept(bag.scans, topics.scan, &out, strict, path);
  const auto odom_kept = Kept(bag.odom, topics.odom, &out, strict, path);
  const auto imu_kept = Kept(bag.imu, topics.imu, &out, strict, path);
  const auto truth_kept = Kept(bag.truth, topics.truth, &out, strict, path);
  out.time_rule = "header.stamp of each message (record times where a topic's stamps are all 0)";
  auto damaged = [&](const std::string& topic, size_t i, const std::string& what) {
    if (strict) throw InputError(path, 0, topic + ": message " + std::to_string(i) + ": " + what);
    ++out.skipped[topic + ": " + what];
  };
  if (!truth_kept.empty()) {
    out.frame_rule = "one frame per " + topics.truth + " message (the ground truth)";
    for (const auto& [i, t] : truth_kept) {
      const ros1::Pose& o = bag.truth[i];
      if (!AllFinite({o.x, o.y, o.z, o.qx, o.qy, o.qz, o.qw})) {
        damaged(topics.truth, i, "non-finite pose");
        continue;
      }
      SensorFrame f;
      f.index = static_cast<int64_t>(out.frames.size());
      f.t = t;
      out.frames.push_back(f);
      GroundTruthPose g;
      g.t = t;
      g.position = {o.x, o.y, o.z};
      g.yaw = YawOf(o.qx, o.qy, o.qz, o.qw);
      out.truth.push_back(g);
      out.truth_orientation.emplace_back(o.qw, o.qx, o.qy, o.qz);
    }
  } else {
    out.frame_rule = "one frame per scan (no " + topics.truth + ": no ground truth)";
  }
  const bool scan_frames = out.frames.empty();
  for (const auto& [i, t] : scan_kept) {
    const ros1::Scan& m = bag.scans[i];
    if (static_cast<int>(m.ranges.size()) != laser.beams || m.angle_min != first.angle_min ||
        m.angle_increment != first.angle_increment) {
      damaged(topics.scan, i, "beam count or geometry differs from the first scan's");
      continue;
    }
    LaserScan s;
    s.t = t;
    s.angle_min = laser.angle_min, s.angle_increment = laser.angle_increment;
    s.range_min = laser.range_min, s.range_max = laser.range_max;
    s.mount_x = laser.mount_x, s.mount_y = laser.mount_y, s.mount_yaw = laser.mount_yaw;
    s.ranges = m.ranges;
    for (float& r : s.ranges) {
      if (std::isnan(r)) {
        damaged(topics.scan, i, "NaN range read as no return");
        r = static_cast<float>(laser.range_max);
      } else if (r == INFINITY) {
        r = static_cast<float>(laser.range_max);  // REP 117: +Inf is no return
      }
    }
    if (scan_frames) {
      SensorFrame f;
      f.index = static_cast<int64_t>(out.frames.size());
      f.t = t;
      f.scan = std::move(s);
      out.frames.push_back(std::move(f));
      continue;
    }
    const size_t k = FrameAtOrAfter(out.frames, t);
    if (k == out.frames.size()) {
      ++out.skipped[topics.scan + ": after the last ground-truth message"];
      continue;
    }
    if (out.frames[k].scan) ++out.skipped[topics.scan + ": two scans before one frame: the older dropped"];
    out.frames[k].scan = std::move(s);
  }
  if (out.frames.empty()) throw InputError(path, 0, "no frame: every scan (or ground-truth message) was skipped");
  auto frame_of = [&](double t) { return std::min(FrameAtOrAfter(out.frames, t), out.frames.size() - 1); };
  for (const auto& [i, t] : odom_kept) {
    const ros1::Pose& o = bag.odom[i];
    if (!AllFinite({o.x, o.y, o.qx, o.qy, o.qz, o.qw})) {
      damaged(topics.odom, i, "non-finite pose");
      continue;
    }
    out.frames[frame_of(t)].odom.push_back({t, o.x, o.y, YawOf(o.qx, o.qy, o.qz, o.qw)});
  }
  for (const auto& [i, t] : imu_kept) {
    const ros1::Imu& m = bag.imu[i];
    if (!AllFinite({m.gx, m.gy, m.gz, m.ax, m.ay, m.az})) {
      damaged(topics.imu, i, "non-finite value");
      continue;
    }
    ImuSample s;
    s.t = t;
    s.gyro_rad_s = {m.gx, m.gy, m.gz};
    s.accel_m_s2 = {m.ax, m.ay, m.az};
    out.frames[frame_of(t)].imu.push_back(s);
  }
  meta.duration_s = written ? written->duration_s : out.frames.back().t - out.frames.front().t;
  out.meta = meta;
  return out;
}

RosbagExport WriteRosbag(const std::string& dir, const std::string& path, const RosbagTopics& topics) {
  DatasetReader reader(dir);
  const DatasetMeta& meta = reader.meta();
  if (!meta.laser) throw InputError(dir + "/meta.json", 0, "key 'laser': this dataset has no laser, which a bag needs");
  std::vector<Eigen::Quaterniond> orientation;
  const std::vector<GroundTruthPose> truth = ReadGroundTruth(dir, &orientation);
  if (truth.size() != reader.size()) {
    throw InputError(dir + "/groundtruth.tum", 0,
                     "has " + std::to_string(truth.size()) + " poses for " + std::to_string(reader.size()) + " frames");
  }
  const LaserInfo& laser = *meta.laser;
  const std::string base = "base_link", laser_frame = "laser", odom_frame = "odom", map_frame = "map";
  StagedFile file(path);  // the bag appears whole or not at all
  const fs::path tmp(file.path());
  RosbagExport report;
  try {
    ros1::Writer bag(tmp.string());
    const double t0 = truth.empty() ? 0.0 : truth.front().t;
    bag.Write(topics.meta, t0, DatasetMetaToJson(meta));
    bag.Write(topics.tf_static, t0,
              std::vector<ros1::Transform>{{base, laser_frame, laser.mount_x, laser.mount_y, 0, 0, 0,
                                            std::sin(laser.mount_yaw / 2), std::cos(laser.mount_yaw / 2)}});
    SensorFrame f;
    for (size_t k = 0; reader.Next(&f); ++k) {
      for (const ImuSample& s : f.imu) {
        const Eigen::Vector3d &g = s.gyro_rad_s, &a = s.accel_m_s2;
        bag.Write(topics.imu, ros1::Imu{{s.t, s.t}, base, g.x(), g.y(), g.z(), a.x(), a.y(), a.z()});
        ++report.imu;
      }
      for (const OdomSample& o : f.odom) {
        bag.Write(topics.odom, ros1::Pose{{o.t, o.t}, odom_frame, base, o.x, o.y, 0, 0, 0, std::sin(o.theta / 2),
                                          std::cos(o.theta / 2)});
        ++report.odometry;
      }
      if (f.scan) {
        bag.Write(topics.scan, ros1::Scan{{f.scan->t, f.scan->t}, laser_frame, static_cast<float>(laser.angle_min),
                                          static_cast<float>(laser.angle_increment), static_cast<float>(laser.range_min),
                                          static_cast<float>(laser.range_max), f.scan->ranges});
        ++report.scans;
      }
      const Eigen::Vector3d& p = truth[k].position;
      const Eigen::Quaterniond& q = orientation[k];
      bag.Write(topics.truth, ros1::Pose{{truth[k].t, truth[k].t}, map_frame, base, p.x(), p.y(), p.z(), q.x(), q.y(),
                                         q.z(), q.w()});
      ++report.truth;
    }
    bag.Close();
  } catch (const std::exception& e) {
    if (dynamic_cast<const InputError*>(&e)) throw;
    throw InputError(path, 0, std::string("write failed: ") + e.what());
  }
  file.Commit();
  return report;
}

}  // namespace semloc
