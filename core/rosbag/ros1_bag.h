// The ROS side of core/rosbag, internal to it: plain copies of the messages semloc reads
// and writes, and bag I/O on them. Its .cc is compiled as C++17, because ROS 1's
// generated message headers use std::allocator<void>::rebind, which C++20 removed; so
// this header includes no semloc header, and semloc's C++20 code includes no ROS one.
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace semloc::ros1 {

constexpr char kLaserScan[] = "sensor_msgs/LaserScan", kOdometry[] = "nav_msgs/Odometry",
               kImu[] = "sensor_msgs/Imu", kTf[] = "tf2_msgs/TFMessage", kString[] = "std_msgs/String";

struct Stamp {
  double header = 0;  // header.stamp, s
  double record = 0;  // the bag's record time, s
};
struct Scan {  // sensor_msgs/LaserScan
  Stamp t;
  std::string frame_id;
  float angle_min = 0, angle_increment = 0, range_min = 0, range_max = 0;
  std::vector<float> ranges;
};
struct Pose {  // nav_msgs/Odometry's pose
  Stamp t;
  std::string frame_id, child_frame_id;
  double x = 0, y = 0, z = 0, qx = 0, qy = 0, qz = 0, qw = 1;
};
struct Imu {  // sensor_msgs/Imu's rates
  Stamp t;
  std::string frame_id;
  double gx = 0, gy = 0, gz = 0, ax = 0, ay = 0, az = 0;
};
struct Transform {  // geometry_msgs/TransformStamped
  std::string parent, child;
  double x = 0, y = 0, z = 0, qx = 0, qy = 0, qz = 0, qw = 1;
};

// Topic names by role; an empty name is not read.
struct Topics {
  std::string scan, odom, imu, truth, tf, tf_static, meta;
};
struct Contents {
  std::map<std::string, long> messages;  // per topic read
  std::vector<Scan> scans;
  std::vector<Pose> odom, truth;
  std::vector<Imu> imu;
  std::vector<Transform> transforms;  // of tf and tf_static, in bag order
  std::string meta;                   // the first std_msgs/String on topics.meta
};

// A bag that cannot be opened or read (truncated, not a bag, a message that does not
// decode); what() says which.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Every topic of the bag and its message type.
std::map<std::string, std::string> TopicTypes(const std::string& path);
// The messages of `topics` (each already checked against TopicTypes), in record-time order.
Contents Read(const std::string& path, const Topics& topics);

class Writer {
 public:
  explicit Writer(const std::string& path);
  ~Writer();
  void Write(const std::string& topic, const Scan& m);
  void Write(const std::string& topic, const Pose& m);  // as nav_msgs/Odometry
  void Write(const std::string& topic, const Imu& m);   // without an orientation
  void Write(const std::string& topic, double t, const std::vector<Transform>& m);
  void Write(const std::string& topic, double t, const std::string& text);  // std_msgs/String
  void Close();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace semloc::ros1
