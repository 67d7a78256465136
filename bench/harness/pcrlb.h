// The posterior Cramér-Rao lower bound (PCRLB) of the pose along a run's true trajectory:
// no estimator fed the same sensors can have a mean squared error below it (Tichavský,
// Muravchik & Nehorai, IEEE TSP 1998). With additive Gaussian process noise and the
// dynamics linearised along the truth, the recursion J_{k+1} = D22 - D21 (J_k + D11)^-1
// D12 is the information filter's: J_{k+1} = (F J_k^-1 F^T + Q)^-1 + E[H^T R^-1 H].
//
// SemanticPcrlb models the data exactly as the simulator makes it, with these
// simplifications, each of which can only lower the bound (the estimator is told more
// than a real one knows), so it stays a lower bound:
//  - the state is x, y, theta (with the IMU also vx, vy) and one Gauss-Markov jitter
//    state per object that drifts (center_gm_px > 0: the detector's correlated
//    box-centre drift, sim/sensors/camera_model.h), propagated through every IMU sample with the true
//    specific force and yaw rate, or through every odometry interval with the true
//    motion and the odometry model's noise (each interval's noise entering at its end);
//  - IMU biases are known (their random walk is left out);
//  - data association is known: each bearing's object is given (the filter only knows
//    its class), and there are no false positives or class confusions;
//  - a box is seen with probability 1 - miss (the simulator's size and blur model) when
//    the object is visible from the true pose; the expected information is that
//    probability times one bearing's (TMN's expectation over the detection events);
//  - the bearing is the box centre's azimuth (not the object centre's, which is what
//    the filter matches), differentiated numerically in position; its derivative in the
//    heading is exactly -1 (a 360-degree camera turning turns every azimuth with it).
// The prior: uniform over the walls' bounding box (variance extent^2 / 12), heading
// uniform (pi^2 / 3), velocity N(0, 1 m/s) per axis (IMU).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sim/motion/trajectory.h"
#include "sim/sensors/camera_model.h"
#include "sim/world/scenario.h"
#include "sim/world/segment_grid.h"

namespace semloc::harness {

// The information-form recursion on a state of fixed size (covariance P = J^-1 kept).
class PcrlbRecursion {
 public:
  explicit PcrlbRecursion(const Eigen::MatrixXd& prior_covariance);
  // x_{k+1} = F x_k + w, w ~ N(0, Q).
  void Predict(const Eigen::MatrixXd& F, const Eigen::MatrixXd& Q);
  // The same for F = [F_a 0; 0 I], Q = [Q_a 0; 0 0] with F_a, Q_a the leading block: the
  // rest of the state does not move (costs k^2 n, not n^3).
  void PredictLeading(const Eigen::MatrixXd& F_a, const Eigen::MatrixXd& Q_a);
  // J += J_z, the measurement's expected Fisher information.
  void Update(const Eigen::MatrixXd& information);
  const Eigen::MatrixXd& covariance() const { return P_; }

 private:
  Eigen::MatrixXd P_;
};

// The expected Fisher information about (x, y, theta) of one bearing to `object` from a
// camera at (x, y, camera_height) with heading theta, noise sigma_rad: grad h grad h^T /
// sigma^2, h the box centre's azimuth (numerical gradient in x, y; -1 in theta).
// nullopt when the object projects to no box from there.
std::optional<Eigen::Vector3d> BearingGradient(const MapObject& object, const EquirectCamera& camera,
                                               const Eigen::Vector3d& pose, double camera_height);

// The expected Fisher information about (x, y, theta) that the bearings of one frame
// taken at m (the camera at m.position, heading m.yaw, turning at m.yaw_rate) hold, as
// SemanticPcrlb counts it: over the boxes visible there, (1 - miss) grad h grad h^T /
// sigma_white^2 (the detector's correlated drift, a state of its own in the bound, left
// out).
Eigen::Matrix3d BearingPoseInformation(const sim::Scenario& scenario, const sim::MotionState& m);

struct PcrlbFrame {
  double t = 0;
  double position_m = 0;       // sqrt(P_xx + P_yy)
  double orientation_rad = 0;  // sqrt(P_thetatheta)
};

enum class PcrlbMotion { kImu, kOdometry };

// The bound frame by frame: Step(t, visible) for each frame's time, ascending, gives the bound at
// t (the recursion is sequential, so a run can step it as its frames come, on the
// simulator's thread: semloc run does, and the bound then costs the run little time of
// its own).
// visible: the boxes visible from the true pose at t (sim::Simulator::visible_boxes(),
// which the simulator computed for its detector anyway); nullptr: the tracker finds them
// itself. Only the semantic bound uses them.
class PcrlbTracker {
 public:
  virtual ~PcrlbTracker() = default;
  virtual PcrlbFrame Step(double t, const std::vector<sim::TrueBox>* visible) = 0;
};
// The trackers of SemanticPcrlb and LaserPcrlb below; throw std::invalid_argument where
// PcrlbUnsupported says why not.
std::unique_ptr<PcrlbTracker> MakeSemanticPcrlb(const sim::Scenario& scenario, PcrlbMotion motion);
std::unique_ptr<PcrlbTracker> MakeLaserPcrlb(const sim::Scenario& scenario);

// The bound at each frame time (ascending) of a semantic run with the given motion model;
// throws std::invalid_argument where PcrlbUnsupported says why not.
std::vector<PcrlbFrame> SemanticPcrlb(const sim::Scenario& scenario, const std::vector<double>& frame_times,
                                      PcrlbMotion motion);

// The bound of a laser run with the odometry motion model (state x, y, theta): every beam
// of every scan, with the simulator's range noise sigma_m, returning with probability
// 1 - dropout - short_return (a short return is treated as lost); the range's gradient
// in the pose from the surface the exact 2D caster finds, and no information from a beam
// within a millimetre of a surface's end, where the range jumps or kinks and has no
// derivative (the regularity the bound needs fails there). The laser at the robot's
// origin, as the simulator puts it.
std::vector<PcrlbFrame> LaserPcrlb(const sim::Scenario& scenario, const std::vector<double>& frame_times);

// The range of the beam at beam_angle (robot frame) from (x, y, theta) = pose, at the
// scan's height, differentiated in the pose (analytically, from the surface the beam
// meets); nullopt for no return, at an edge or grazing.
std::optional<Eigen::Vector3d> RangeGradient(const sim::SegmentGrid& world, const Eigen::Vector3d& pose,
                                             double beam_angle, double height, double range_max);

// Why the bound is not computed for this run ("" when it is): the semantic method with a
// camera and the motion sensor it uses, or the laser method with a laser and odometry;
// and no kidnaps or faults, which it does not model.
std::string PcrlbUnsupported(const sim::Scenario& scenario, bool semantic, bool odometry_used);

}  // namespace semloc::harness
