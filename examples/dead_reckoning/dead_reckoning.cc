// A localization method from outside semloc: wheel-odometry dead reckoning from the
// scenario's prior pose (localization.init: prior, prior: [x, y, theta]), as a plugin
// (localization/plugin.h). It is the baseline every map-based method should beat: its
// error grows without bound, since nothing it reads ever corrects it.
//
// Each odometry sample's motion since the previous one, in the previous sample's frame,
// is applied to the estimate. The covariance grows as the odometry motion model's
// (Thrun, Burgard and Fox, Probabilistic Robotics, Table 5.6), linearised: per step of
// translation d and rotation r, the along- and cross-track variances grow by
// (alpha3 d + alpha4 |r|)^2 and the heading's by (alpha1 |r| + alpha2 d)^2, rotated into
// the map frame. Options (localization.plugin.options): alpha1..alpha4, default
// 0.05, 0.02, 0.05, 0.02 (AMCL's).
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>

#include "localization/plugin.h"

namespace {

class DeadReckoning final : public semloc::Localizer {
 public:
  DeadReckoning(const semloc::PipelineOptions& options, const nlohmann::json& o)
      : x_(options.prior_x), y_(options.prior_y), theta_(options.prior_theta) {
    alpha_[0] = o.value("alpha1", 0.05), alpha_[1] = o.value("alpha2", 0.02);
    alpha_[2] = o.value("alpha3", 0.05), alpha_[3] = o.value("alpha4", 0.02);
    for (const double a : alpha_)
      if (!(a >= 0) || !std::isfinite(a)) throw std::invalid_argument("alpha1..alpha4: expected finite values >= 0");
    if (options.global_init) {
      throw std::invalid_argument("dead reckoning needs a start pose: localization.init: prior, prior: [x, y, theta]");
    }
    const double s = options.prior_sigma_xy, st = options.prior_sigma_theta;
    covariance_.diagonal() << s * s, s * s, st * st;
  }

  semloc::FrameEstimate Process(const semloc::SensorFrame& frame) override {
    semloc::ScopedStageTimer timer(&times_, "dead_reckoning");
    for (const semloc::OdomSample& o : frame.odom) {
      if (last_) Step(*last_, o);
      last_ = o;
    }
    semloc::FrameEstimate e;
    e.t = frame.t;
    e.pose.x = x_, e.pose.y = y_, e.pose.theta = theta_;
    e.pose.covariance = covariance_;
    e.pose.position_spread_m = std::sqrt(covariance_(0, 0) + covariance_(1, 1));
    e.pose.mode_mass = 1;
    e.pose.localized = true;  // one hypothesis, always: it never knows it is lost
    return e;
  }

  const semloc::StageTimes& times() const override { return times_; }

 private:
  void Step(const semloc::OdomSample& a, const semloc::OdomSample& b) {
    const double dx = b.x - a.x, dy = b.y - a.y, c = std::cos(a.theta), s = std::sin(a.theta);
    const double fx = c * dx + s * dy, fy = -s * dx + c * dy;  // in a's frame
    const double r = std::remainder(b.theta - a.theta, 2 * M_PI), d = std::hypot(fx, fy);
    const double cs = std::cos(theta_), sn = std::sin(theta_);
    x_ += cs * fx - sn * fy;
    y_ += sn * fx + cs * fy;
    theta_ = std::remainder(theta_ + r, 2 * M_PI);
    const double along = alpha_[2] * d + alpha_[3] * std::abs(r), heading = alpha_[0] * std::abs(r) + alpha_[1] * d;
    Eigen::Matrix2d rot;
    rot << cs, -sn, sn, cs;
    covariance_.topLeftCorner<2, 2>() += rot * (Eigen::Vector2d(along * along, along * along).asDiagonal()) * rot.transpose();
    covariance_(2, 2) += heading * heading;
  }

  double x_, y_, theta_;
  double alpha_[4];
  Eigen::Matrix3d covariance_ = Eigen::Matrix3d::Zero();
  std::optional<semloc::OdomSample> last_;
  semloc::StageTimes times_;
};

std::unique_ptr<semloc::Localizer> Make(const semloc::FloorPlan& /*map*/, const semloc::PipelineOptions& options,
                                        const std::string& options_json) {
  const nlohmann::json o = nlohmann::json::parse(options_json);
  return std::make_unique<DeadReckoning>(options, o);
}

semloc::SensorStreams Reads() {
  semloc::SensorStreams s;
  s.detections = s.features = s.images = s.imu = s.laser = false;  // wheel odometry only
  return s;
}

}  // namespace

SEMLOC_LOCALIZER_PLUGIN("dead_reckoning", Make, Reads(), "odometry")
