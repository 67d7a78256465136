#include "core/rosbag/ros1_bag.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/LaserScan.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>

namespace semloc::ros1 {
namespace {

// ros::Time holds no negative time, and a bag no record time below TIME_MIN.
ros::Time HeaderTime(double t) { return t <= 0 ? ros::Time(0, 0) : ros::Time(t); }
ros::Time RecordTime(double t) { return std::max(HeaderTime(t), ros::TIME_MIN); }

Stamp StampOf(const std_msgs::Header& h, const rosbag::MessageInstance& m) {
  return {h.stamp.toSec(), m.getTime().toSec()};
}

template <class F>
auto Guarded(const std::string& path, F f) {
  try {
    return f();
  } catch (const rosbag::BagException& e) {
    throw Error(std::string("cannot read the bag (truncated, or not a ROS 1 bag?): ") + e.what());
  } catch (const ros::Exception& e) {
    throw Error(std::string("cannot decode a message (truncated bag?): ") + e.what());
  }
}

}  // namespace

std::map<std::string, std::string> TopicTypes(const std::string& path) {
  return Guarded(path, [&] {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    rosbag::View all(bag);
    std::map<std::string, std::string> types;
    for (const rosbag::ConnectionInfo* c : all.getConnections()) types[c->topic] = c->datatype;
    return types;
  });
}

Contents Read(const std::string& path, const Topics& topics) {
  return Guarded(path, [&] {
    rosbag::Bag bag(path, rosbag::bagmode::Read);
    std::vector<std::string> wanted;
    for (const std::string* t : {&topics.scan, &topics.odom, &topics.imu, &topics.truth, &topics.tf, &topics.tf_static,
                                 &topics.meta})
      if (!t->empty()) wanted.push_back(*t);
    Contents c;
    rosbag::View view(bag, rosbag::TopicQuery(wanted));
    for (const rosbag::MessageInstance& m : view) {
      const std::string& topic = m.getTopic();
      ++c.messages[topic];
      if (topic == topics.scan) {
        const auto s = m.instantiate<sensor_msgs::LaserScan>();
        c.scans.push_back({StampOf(s->header, m), s->header.frame_id, s->angle_min, s->angle_increment, s->range_min,
                           s->range_max, s->ranges});
      } else if (topic == topics.odom || topic == topics.truth) {
        const auto o = m.instantiate<nav_msgs::Odometry>();
        const auto& p = o->pose.pose.position;
        const auto& q = o->pose.pose.orientation;
        (topic == topics.odom ? c.odom : c.truth)
            .push_back({StampOf(o->header, m), o->header.frame_id, o->child_frame_id, p.x, p.y, p.z, q.x, q.y, q.z, q.w});
      } else if (topic == topics.imu) {
        const auto i = m.instantiate<sensor_msgs::Imu>();
        const auto &g = i->angular_velocity, &a = i->linear_acceleration;
        c.imu.push_back({StampOf(i->header, m), i->header.frame_id, g.x, g.y, g.z, a.x, a.y, a.z});
      } else if (topic == topics.tf || topic == topics.tf_static) {
        const auto tf = m.instantiate<tf2_msgs::TFMessage>();
        for (const geometry_msgs::TransformStamped& t : tf->transforms) {
          const auto& p = t.transform.translation;
          const auto& q = t.transform.rotation;
          c.transforms.push_back({t.header.frame_id, t.child_frame_id, p.x, p.y, p.z, q.x, q.y, q.z, q.w});
        }
      } else if (topic == topics.meta && c.meta.empty()) {
        c.meta = m.instantiate<std_msgs::String>()->data;
      }
    }
    return c;
  });
}

struct Writer::Impl {
  rosbag::Bag bag;
};

Writer::Writer(const std::string& path) : impl_(std::make_unique<Impl>()) {
  Guarded(path, [&] {
    impl_->bag.open(path, rosbag::bagmode::Write);
    return 0;
  });
}

Writer::~Writer() {
  // rosbag::Bag's destructor closes the file and throws BagIOException when that write
  // fails (a full disk), which would end the program from a destructor. Close here, and
  // after a failure leave the Bag unreleased: one leaked handle on an error path.
  try {
    impl_->bag.close();
    return;
  } catch (const std::exception&) {
  }
  static_cast<void>(impl_.release());
}

void Writer::Write(const std::string& topic, const Scan& s) {
  sensor_msgs::LaserScan m;
  m.header.stamp = HeaderTime(s.t.header);
  m.header.frame_id = s.frame_id;
  m.angle_min = s.angle_min, m.angle_increment = s.angle_increment;
  m.angle_max = s.angle_min + (s.ranges.empty() ? 0 : (s.ranges.size() - 1) * s.angle_increment);
  m.range_min = s.range_min, m.range_max = s.range_max;
  m.ranges = s.ranges;
  impl_->bag.write(topic, RecordTime(s.t.record), m);
}

void Writer::Write(const std::string& topic, const Pose& p) {
  nav_msgs::Odometry m;
  m.header.stamp = HeaderTime(p.t.header);
  m.header.frame_id = p.frame_id;
  m.child_frame_id = p.child_frame_id;
  m.pose.pose.position.x = p.x, m.pose.pose.position.y = p.y, m.pose.pose.position.z = p.z;
  m.pose.pose.orientation.x = p.qx, m.pose.pose.orientation.y = p.qy;
  m.pose.pose.orientation.z = p.qz, m.pose.pose.orientation.w = p.qw;
  impl_->bag.write(topic, RecordTime(p.t.record), m);
}

void Writer::Write(const std::string& topic, const Imu& i) {
  sensor_msgs::Imu m;
  m.header.stamp = HeaderTime(i.t.header);
  m.header.frame_id = i.frame_id;
  m.orientation_covariance[0] = -1;  // sensor_msgs/Imu: no orientation estimate
  m.angular_velocity.x = i.gx, m.angular_velocity.y = i.gy, m.angular_velocity.z = i.gz;
  m.linear_acceleration.x = i.ax, m.linear_acceleration.y = i.ay, m.linear_acceleration.z = i.az;
  impl_->bag.write(topic, RecordTime(i.t.record), m);
}

void Writer::Write(const std::string& topic, double t, const std::vector<Transform>& transforms) {
  tf2_msgs::TFMessage m;
  for (const Transform& x : transforms) {
    geometry_msgs::TransformStamped s;
    s.header.stamp = HeaderTime(t);
    s.header.frame_id = x.parent;
    s.child_frame_id = x.child;
    s.transform.translation.x = x.x, s.transform.translation.y = x.y, s.transform.translation.z = x.z;
    s.transform.rotation.x = x.qx, s.transform.rotation.y = x.qy, s.transform.rotation.z = x.qz;
    s.transform.rotation.w = x.qw;
    m.transforms.push_back(s);
  }
  impl_->bag.write(topic, RecordTime(t), m);
}

void Writer::Write(const std::string& topic, double t, const std::string& text) {
  std_msgs::String m;
  m.data = text;
  impl_->bag.write(topic, RecordTime(t), m);
}

void Writer::Close() { impl_->bag.close(); }

}  // namespace semloc::ros1
