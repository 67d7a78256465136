#include "bench/harness/pcrlb.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include "core/angles.h"
#include "sim/motion/trajectory.h"
#include "sim/sensors/camera_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/segment_grid.h"

namespace semloc::harness {
namespace {

constexpr int kPose = 5;  // x, y, theta, vx, vy

Eigen::MatrixXd InverseSpd(const Eigen::MatrixXd& a) {
  const Eigen::MatrixXd s = 0.5 * (a + a.transpose());
  return s.llt().solve(Eigen::MatrixXd::Identity(s.rows(), s.cols()));
}

// The pose block (x, y, theta: the state's first three) from t_prev to t under the
// odometry model: the pose moves by the true body motion (F only); at each odometry
// sample the noise of its interval (Probabilistic Robotics Table 5.6, as
// sim/sensors/odometry_model.cc draws it) enters, mapped through the interval's motion.
// Entering at the interval's end rather than spread over it, it reaches a frame inside
// the interval late: less noise, so still a lower bound.
void PropagateOdometry(const sim::Trajectory& walk, const sim::OdometrySpec& odo, double t_prev, double t,
                       PcrlbRecursion* bound) {
  auto move = [&](double a, double b) {
    const Eigen::Vector3d d = walk.BodyMotion(a, b);
    const double th = walk.At(a).yaw, c = std::cos(th), sn = std::sin(th);
    Eigen::MatrixXd F = Eigen::MatrixXd::Identity(3, 3);
    F(0, 2) = -sn * d.x() - c * d.y();
    F(1, 2) = c * d.x() - sn * d.y();
    bound->PredictLeading(F, Eigen::MatrixXd::Zero(3, 3));
  };
  auto noise = [&](double a, double b) {
    const Eigen::Vector3d d = walk.BodyMotion(a, b);
    const double trans = std::hypot(d.x(), d.y());
    const double rot1 = trans > 1e-6 ? std::atan2(d.y(), d.x()) : 0.0, rot2 = AngleDiff(d.z(), rot1);
    const Eigen::Vector3d var(odo.alpha1 * rot1 * rot1 + odo.alpha2 * trans * trans,
                              odo.alpha3 * trans * trans + odo.alpha4 * (rot1 * rot1 + rot2 * rot2),
                              odo.alpha1 * rot2 * rot2 + odo.alpha2 * trans * trans);
    const double h = walk.At(a).yaw + rot1;
    Eigen::Matrix3d G;  // d(pose at b) / d(rot1, trans, rot2)
    G << -trans * std::sin(h), std::cos(h), 0, trans * std::cos(h), std::sin(h), 0, 1, 0, 1;
    bound->PredictLeading(Eigen::MatrixXd::Identity(3, 3), G * var.asDiagonal() * G.transpose());
  };
  double a = t_prev;  // the odometry samples in (t_prev, t], then on to t
  for (int64_t i = static_cast<int64_t>(std::floor(t_prev * odo.rate_hz)) + 1; i / odo.rate_hz <= t; ++i) {
    const double sample = i / odo.rate_hz;
    move(a, sample);
    noise(std::max(0.0, (i - 1) / odo.rate_hz), sample);
    a = sample;
  }
  if (a < t) move(a, t);
}

// The prior's position variances: uniform over the walls' bounding box.
Eigen::Vector2d PositionPrior(const FloorPlan& plan) {
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(INFINITY), hi = -lo;
  for (const Wall& w : plan.walls)
    for (const Eigen::Vector2d& p : w.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector2d extent = (hi - lo).cwiseMax(1.0);
  return extent.cwiseProduct(extent) / 12;
}

PcrlbFrame FrameOf(double t, const Eigen::MatrixXd& P) {
  return {t, std::sqrt(std::max(0.0, P(0, 0) + P(1, 1))), std::sqrt(std::max(0.0, P(2, 2)))};
}

}  // namespace

PcrlbRecursion::PcrlbRecursion(const Eigen::MatrixXd& prior_covariance) : P_(prior_covariance) {}

void PcrlbRecursion::Predict(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q) {
  P_ = F * P_ * F.transpose() + Q;
}

void PcrlbRecursion::PredictLeading(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q) {
  const int k = static_cast<int>(F.rows()), rest = static_cast<int>(P_.rows()) - k;
  P_.topLeftCorner(k, k) = F * P_.topLeftCorner(k, k) * F.transpose() + Q;
  P_.topRightCorner(k, rest) = F * P_.topRightCorner(k, rest);
  P_.bottomLeftCorner(rest, k) = P_.topRightCorner(k, rest).transpose();
}

void PcrlbRecursion::Update(const Eigen::MatrixXd& information) { P_ = InverseSpd(InverseSpd(P_) + information); }

std::optional<Eigen::Vector3d> BearingGradient(const MapObject& object, const EquirectCamera& camera,
                                               const Eigen::Vector3d& pose, double camera_height) {
  auto h = [&](const Eigen::Vector3d& p) -> std::optional<double> {
    const auto box = sim::ProjectBox(object, camera, {p.x(), p.y(), camera_height}, p.z());
    if (!box) return std::nullopt;
    return camera.BearingFromU(box->u);
  };
  Eigen::Vector3d g;
  for (int k = 0; k < 2; ++k) {
    constexpr double kStep = 1e-5;
    Eigen::Vector3d plus = pose, minus = pose;
    plus[k] += kStep, minus[k] -= kStep;
    const auto a = h(plus), b = h(minus);
    if (!a || !b) return std::nullopt;
    g[k] = WrapAngle(*a - *b) / (2 * kStep);
  }
  g[2] = -1;  // every azimuth turns with the camera
  return g;
}

std::string PcrlbUnsupported(const sim::Scenario& s, bool semantic, bool odometry_used) {
  if (!semantic && !(s.sensors.laser.enabled && odometry_used)) return "the laser bound needs the laser and odometry";
  if (semantic && !s.sensors.camera.enabled) return "the bound needs the camera";
  if (!(odometry_used ? s.sensors.odometry.enabled : s.sensors.imu.enabled)) return "the bound needs the motion sensor";
  if (!s.trajectory.kidnaps.empty()) return "the bound does not model kidnaps";
  if (!s.faults.empty()) return "the bound does not model faults";
  return "";
}

namespace {

// One frame's bearings as the bound counts them: each visible box's object, its bearing's
// gradient in the pose and its weight (detection probability / white variance).
struct BearingTerm {
  int object = 0;
  Eigen::Vector3d gradient;
  double weight = 0;
};

std::vector<BearingTerm> FrameBearings(const FloorPlan& plan, const std::vector<sim::TrueBox>& visible,
                                       const EquirectCamera& camera, const sim::DetectionNoise& detector,
                                       const sim::CameraSpec& cam, const sim::MotionState& m) {
  std::vector<BearingTerm> out;
  for (const sim::TrueBox& box : visible) {
    const double detected = detector.DetectionProbability(box, m.yaw_rate);
    const double sigma_white = detector.CenterWhitePx(box, m.yaw_rate) * 2 * kPi / cam.width;
    const auto g = BearingGradient(plan.objects[box.object], camera, {m.position.x(), m.position.y(), m.yaw},
                                   m.position.z());
    if (g && detected > 0) out.push_back({box.object, *g, detected / (sigma_white * sigma_white)});
  }
  return out;
}

class SemanticPcrlbTracker : public PcrlbTracker {
 public:
  SemanticPcrlbTracker(const sim::Scenario& s, PcrlbMotion motion)
      : odometry_(motion == PcrlbMotion::kOdometry),
        plan_(sim::SensedWorld(s)),
        world_(plan_),
        walk_(s.trajectory, s.duration_s, s.seed),
        cam_(s.sensors.camera),
        camera_{cam_.width, cam_.height},
        detector_(cam_, plan_, s.classes, s.seed),  // for its detection and noise model only
        imu_(s.sensors.imu),
        odo_(s.sensors.odometry),
        pose_dims_(odometry_ ? 3 : kPose),  // x, y, theta (, vx, vy)
        objects_(static_cast<int>(plan_.objects.size())),
        sigma_gm_(DriftSigmas()),
        drift_state_(DriftStates()),
        n_(pose_dims_ + static_cast<int>(sigma_gm_.size())),
        bound_(Prior()) {}

  PcrlbFrame Step(double t, const std::vector<sim::TrueBox>* visible) override {
    if (t_prev_ && t > *t_prev_) Predict(*t_prev_, t);
    t_prev_ = t;
    const sim::MotionState m = walk_.At(t);
    Eigen::MatrixXd information = Eigen::MatrixXd::Zero(n_, n_);
    std::vector<sim::TrueBox> found;
    if (!visible) found = sim::VisibleBoxes(plan_, world_, cam_, m.position, m.yaw);
    for (const BearingTerm& b : FrameBearings(plan_, visible ? *visible : found, camera_, detector_, cam_, m)) {
      Eigen::VectorXd h = Eigen::VectorXd::Zero(n_);
      h.head<3>() = b.gradient;
      const int drift = drift_state_[static_cast<size_t>(b.object)];
      if (drift >= 0) h[drift] = 1;  // the object's jitter adds to its bearing
      information += b.weight * h * h.transpose();
    }
    bound_.Update(information);
    return FrameOf(t, bound_.covariance());
  }

 private:
  Eigen::MatrixXd Prior() const {
    Eigen::VectorXd prior(n_);
    for (size_t j = 0; j < sigma_gm_.size(); ++j) prior[pose_dims_ + static_cast<int>(j)] = sigma_gm_[j] * sigma_gm_[j];
    prior.head<2>() = PositionPrior(plan_);
    prior[2] = kPi * kPi / 3;
    if (!odometry_) prior.segment<2>(3).setOnes();
    return prior.asDiagonal().toDenseMatrix();
  }

  // One IMU step of dt from state m: F and Q of the pose block (Q does not depend on the
  // heading: the accelerometer's noise is isotropic in the plane).
  void PredictImu(const sim::MotionState& m, double dt) {
    const double accel_var_rate = imu_.accel_noise_density_m_s2_sqrt_hz * imu_.accel_noise_density_m_s2_sqrt_hz;
    const double gyro_var_rate = imu_.gyro_noise_density_rad_s_sqrt_hz * imu_.gyro_noise_density_rad_s_sqrt_hz;
    Eigen::MatrixXd F = Eigen::MatrixXd::Identity(kPose, kPose), Q = Eigen::MatrixXd::Zero(kPose, kPose);
    const Eigen::Vector2d sa(-m.acceleration.y(), m.acceleration.x());  // d(R(theta) a_body)/dtheta
    F(0, 3) = F(1, 4) = dt;
    F(0, 2) = 0.5 * dt * dt * sa.x(), F(1, 2) = 0.5 * dt * dt * sa.y();
    F(3, 2) = dt * sa.x(), F(4, 2) = dt * sa.y();
    const double qa = accel_var_rate / dt, qg = gyro_var_rate / dt;  // white noise of one sample
    for (int k = 0; k < 2; ++k) {
      Q(k, k) = 0.25 * dt * dt * dt * dt * qa;
      Q(k, 3 + k) = Q(3 + k, k) = 0.5 * dt * dt * dt * qa;
      Q(3 + k, 3 + k) = dt * dt * qa;
    }
    Q(2, 2) = dt * dt * qg;
    bound_.PredictLeading(F, Q);
  }

  void Predict(double t_prev, double t) {
    if (odometry_) {
      PropagateOdometry(walk_, odo_, t_prev, t, &bound_);
    } else {
      const int steps = std::max(1, static_cast<int>(std::lround((t - t_prev) * imu_.rate_hz)));
      const double dt = (t - t_prev) / steps;
      for (int i = 0; i < steps; ++i) PredictImu(walk_.At(t_prev + i * dt), dt);
    }
    const double phi = std::exp(-(t - t_prev) / cam_.gm_tau_s);  // the jitter states, per frame
    Eigen::MatrixXd F = Eigen::MatrixXd::Identity(n_, n_), Q = Eigen::MatrixXd::Zero(n_, n_);
    for (size_t j = 0; j < sigma_gm_.size(); ++j) {
      const int k = pose_dims_ + static_cast<int>(j);
      F(k, k) = phi;
      Q(k, k) = sigma_gm_[j] * sigma_gm_[j] * (1 - phi * phi);
    }
    bound_.Predict(F, Q);
  }

  const bool odometry_;
  const FloorPlan plan_;
  const sim::CollisionWorld world_;
  const sim::Trajectory walk_;
  const sim::CameraSpec cam_;
  const EquirectCamera camera_;
  const sim::DetectionNoise detector_;
  const sim::ImuSpec imu_;
  const sim::OdometrySpec odo_;
  const int pose_dims_, objects_;
  // The centre drift (rad) of each object that drifts. An object without drift
  // (center_gm_px 0) has no drift state: a state of variance 0 would make the recursion's
  // matrices singular.
  std::vector<double> DriftSigmas() const {
    std::vector<double> out;
    for (int j = 0; j < objects_; ++j)
      if (const double s = detector_.CenterDriftPx(j) * 2 * kPi / cam_.width; s > 0) out.push_back(s);
    return out;
  }
  // Per object: the index of its drift state in the state vector, or -1.
  std::vector<int> DriftStates() const {
    std::vector<int> out;
    int next = pose_dims_;
    for (int j = 0; j < objects_; ++j) out.push_back(detector_.CenterDriftPx(j) * 2 * kPi / cam_.width > 0 ? next++ : -1);
    return out;
  }

  const std::vector<double> sigma_gm_;
  const std::vector<int> drift_state_;
  const int n_;
  PcrlbRecursion bound_;
  std::optional<double> t_prev_;
};

class LaserPcrlbTracker : public PcrlbTracker {
 public:
  explicit LaserPcrlbTracker(const sim::Scenario& s)
      : plan_(sim::SensedWorld(s)),
        world_(plan_, sim::CollisionWorld::kWall),  // the laser's exact 2D caster
        walk_(s.trajectory, s.duration_s, s.seed),
        laser_(s.sensors.laser),
        odo_(s.sensors.odometry),
        angle_min_(-laser_.fov_deg / 2 * kPi / 180),
        increment_(laser_.fov_deg * kPi / 180 / (laser_.beams - 1)),
        valid_(std::max(0.0, 1 - laser_.dropout_prob - laser_.short_return_prob)),
        bound_(Prior()) {}

  PcrlbFrame Step(double t, const std::vector<sim::TrueBox>* /*visible*/) override {
    if (t_prev_ && t > *t_prev_) PropagateOdometry(walk_, odo_, *t_prev_, t, &bound_);
    // A scan taken since the previous frame (k / rate in (t_prev, t], or at t on the
    // first), weighed at the frame's true pose.
    const bool scan = !t_prev_ || std::floor(t * laser_.rate_hz + 1e-9) > std::floor(*t_prev_ * laser_.rate_hz + 1e-9);
    t_prev_ = t;
    if (scan) {
      const sim::MotionState m = walk_.At(t);
      const Eigen::Vector3d pose(m.position.x(), m.position.y(), m.yaw);
      Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
      for (int i = 0; i < laser_.beams; ++i) {
        const auto g = RangeGradient(world_, pose, angle_min_ + i * increment_, laser_.height_m, laser_.range_max_m);
        if (g) information += valid_ / (laser_.sigma_m * laser_.sigma_m) * *g * g->transpose();
      }
      bound_.Update(information);
    }
    return FrameOf(t, bound_.covariance());
  }

 private:
  Eigen::MatrixXd Prior() const {
    Eigen::VectorXd prior(3);
    prior << PositionPrior(plan_), kPi * kPi / 3;
    return prior.asDiagonal().toDenseMatrix();
  }

  const FloorPlan plan_;
  const sim::SegmentGrid world_;
  const sim::Trajectory walk_;
  const sim::LaserSpec laser_;
  const sim::OdometrySpec odo_;
  const double angle_min_, increment_, valid_;
  PcrlbRecursion bound_;
  std::optional<double> t_prev_;
};

std::vector<PcrlbFrame> StepAll(PcrlbTracker* tracker, const std::vector<double>& frame_times) {
  std::vector<PcrlbFrame> out;
  out.reserve(frame_times.size());
  for (const double t : frame_times) out.push_back(tracker->Step(t, nullptr));
  return out;
}

}  // namespace

std::unique_ptr<PcrlbTracker> MakeSemanticPcrlb(const sim::Scenario& s, PcrlbMotion motion) {
  if (const std::string why = PcrlbUnsupported(s, true, motion == PcrlbMotion::kOdometry); !why.empty()) {
    throw std::invalid_argument(why);
  }
  return std::make_unique<SemanticPcrlbTracker>(s, motion);
}

std::unique_ptr<PcrlbTracker> MakeLaserPcrlb(const sim::Scenario& s) {
  if (const std::string why = PcrlbUnsupported(s, false, true); !why.empty()) throw std::invalid_argument(why);
  return std::make_unique<LaserPcrlbTracker>(s);
}

Eigen::Matrix3d BearingPoseInformation(const sim::Scenario& s, const sim::MotionState& m) {
  const FloorPlan plan = sim::SensedWorld(s);
  const sim::CollisionWorld world(plan);
  const sim::CameraSpec& cam = s.sensors.camera;
  const sim::DetectionNoise detector(cam, plan, s.classes, s.seed);
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  for (const BearingTerm& b : FrameBearings(plan, sim::VisibleBoxes(plan, world, cam, m.position, m.yaw),
                                            EquirectCamera{cam.width, cam.height}, detector, cam, m)) {
    information += b.weight * b.gradient * b.gradient.transpose();
  }
  return information;
}

std::vector<PcrlbFrame> SemanticPcrlb(const sim::Scenario& s, const std::vector<double>& frame_times,
                                      PcrlbMotion motion) {
  return StepAll(MakeSemanticPcrlb(s, motion).get(), frame_times);
}

std::vector<PcrlbFrame> LaserPcrlb(const sim::Scenario& s, const std::vector<double>& frame_times) {
  return StepAll(MakeLaserPcrlb(s).get(), frame_times);
}

std::optional<Eigen::Vector3d> RangeGradient(const sim::SegmentGrid& world, const Eigen::Vector3d& pose,
                                             double beam_angle, double height, double range_max) {
  const double a = pose.z() + beam_angle;
  const Eigen::Vector2d u(std::cos(a), std::sin(a)), u_perp(-u.y(), u.x());
  const sim::SegmentGrid::Hit hit = world.Cast(pose.head<2>(), u, height, range_max, sim::CollisionWorld::kIgnoreNone);
  // Within a millimetre of a segment's end the range jumps to another surface (or kinks
  // at a corner): no derivative there, and no information counted.
  if (!hit.hit || hit.from_end_m < 1e-3) return std::nullopt;
  // The surface n . q = c met at q = p + r u: r = (c - n . p) / (n . u), so dr/dp =
  // -n / (n . u), and u turning with theta, dr/dtheta = -r (n . u_perp) / (n . u).
  const double nu = hit.normal.dot(u);
  if (std::abs(nu) < 1e-9) return std::nullopt;  // grazing: the range is not differentiable
  Eigen::Vector3d g;
  g.head<2>() = -hit.normal / nu;
  g.z() = -hit.distance * hit.normal.dot(u_perp) / nu;
  return g;
}

}  // namespace semloc::harness
