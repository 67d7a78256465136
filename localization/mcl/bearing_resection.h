// Camera-only global relocalization for the semantic filter: poses from a frame's
// class-labelled bearings by resection, scored against all of them.
//
// Resection: a robot at (x, y, theta) sees map point m_i at bearing alpha_i (robot
// frame, counter-clockwise) when (m_i - p) is parallel to (cos(theta + alpha_i),
// sin(theta + alpha_i)). Their cross product, expanded, is linear in
// (c, s, u, v) = (cos theta, sin theta, x c + y s, x s - y c):
//   c (m_x sin a - m_y cos a) + s (m_x cos a + m_y sin a) - v cos a - u sin a = 0,
// so three bearings give the pose in closed form (the null vector of a 3 x 4 matrix,
// scaled to c^2 + s^2 = 1, its sign the one that puts the points in front), and more give
// its least-squares fit (the smallest right singular vector). Degenerate when the robot
// stands on the circle through the three points (the "danger circle") or they are
// collinear with it.
//
// Hypotheses: every triplet of the frame's bearings (of known classes; at most 40 of
// them, the rarest classes'), each matched to
// every triple of same-class map objects within range (three distinct objects), is
// resected; a pose in the map's free space is scored by the filter's own likelihood of
// all the frame's bearings (SemanticMcl::LogLikelihood); the strongest are refitted to
// every bearing their pose associates (as RANSAC's local optimisation refits a sample's
// model to its inliers), and the best poses at least min_separation apart become the
// modes, weighted by their likelihoods.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "localization/mcl/particles.h"
#include "localization/mcl/semantic_mcl.h"

namespace semloc {

// The pose (x, y, theta) that sees points[i] at bearings[i]; nullopt for fewer than three,
// a degenerate geometry (the two smallest singular values within a factor
// degenerate_ratio), or a fit that leaves a point behind the bearing (cos < 0).
std::optional<Eigen::Vector3d> ResectBearings(const std::vector<Eigen::Vector2d>& points,
                                              const std::vector<double>& bearings, double degenerate_ratio = 1e-3);

struct ResectionOptions {
  bool enabled = false;
  int max_candidates = 2000;   // resected poses scored per frame at most (triplets in a fixed order)
  // The strongest this many are refitted to all the bearings within refit_gate_rad of a
  // same-class object (least-squares resection, twice).
  int refit_candidates = 50;
  double refit_gate_rad = 0.2;
  int modes = 8;               // hypotheses kept
  double min_separation_m = 1.0, min_separation_rad = 0.5;  // between modes (either apart)
  // Seeding (as the laser relocalizer's, docs/relocation.md): uniform within radius_m and
  // +-half_angle_rad of each mode, the modes sharing the particles by weight.
  double radius_m = 0.5, half_angle_rad = 0.2;
  // When: at the first frame with enough bearings (global initialisation), and when the
  // bearings stop fitting: the filter's mean bearing likelihood, short- against
  // long-term average, w_fast < (1 - trigger) w_slow, at least cooldown_frames after the
  // last round; then the cloud is resampled and lost_fraction of it re-seeded, unless the
  // filter is localized at a pose whose bearing log-likelihood is within confirm_nats of
  // the strongest hypothesis's (the bearings do not contradict it; 3 ln 99, the mode
  // verifier's decide_nats).
  double trigger = 0.5, alpha_slow = 0.05, alpha_fast = 0.5;
  double confirm_nats = 13.8;
  int cooldown_frames = 30;
  double lost_fraction = 0.5;
  // Every check_frames frames a round is held even when the trigger has not fired: the
  // trigger sees only a fall of the fit, not a filter that has fitted a wrong place from
  // its first frame. It re-seeds as above unless the filter is confirmed; a confirmed
  // check leaves the trigger's averages and cooldown as they were. 0: off.
  int check_frames = 0;
  // Each hypothesis that stays ahead of a localized filter's estimate from round to round
  // (the same place, carried by the estimate's motion between the rounds: within
  // min_separation) adds up its advantage, and the filter is re-seeded when a sum passes
  // confirm_nats, as a single round's would. A place the estimate beats, or that is not
  // among a round's hypotheses, starts again. For evidence that one frame gives too
  // little of (check_frames rounds, most often). Off by default.
  bool accumulate = false;

  bool IsValid(std::string* error) const;  // "Violated constraint: resection.modes >= 1"
};

class BearingRelocalizer {
 public:
  // filter: scores candidate poses (its bearing likelihood and map); it and map must
  // outlive this. seed_at_start false (a filter started from a prior): the first seeding
  // waits for the trigger. Throws std::invalid_argument for invalid options.
  BearingRelocalizer(const FloorPlan& map, const SemanticMcl& filter, const ResectionOptions& options,
                     bool seed_at_start = true);

  // The modes of one frame's bearings, strongest first, weights summing to 1; empty when
  // no three bearings of known classes resect to a pose in the map.
  std::vector<PoseHypothesis> Hypotheses(const std::vector<BearingObservation>& z) const;

  // Feeds the trigger with the filter's mean bearing likelihood after an update
  // (SemanticMcl::mean_bearing_likelihood); true when the filter should be seeded from
  // this frame's Hypotheses: no seeding yet (with seed_at_start), the trigger, or the
  // periodic check (check_frames).
  bool ShouldSeed(double mean_bearing_likelihood);
  // This frame's hypotheses were answered: the filter seeded around them (reseeded), or
  // found localized at the strongest. The periodic check's count restarts; the trigger's
  // averages and cooldown restart too unless a check (not the trigger) found the filter
  // confirmed.
  void Seeded(bool reseeded = true);
  // Whether a localized filter at `now` (bearing log-likelihood ll_now) stands against
  // this round's hypotheses `modes` (strongest first; ll: their log-likelihoods):
  // ll_now >= ll[0] - confirm_nats, and with accumulate every place's summed advantage
  // (above) is at most confirm_nats too. Without accumulate only modes[0] is read.
  bool Confirmed(const PoseEstimate& now, double ll_now, const std::vector<PoseHypothesis>& modes,
                 const std::vector<double>& ll);
  bool seeded_once() const { return seeded_once_; }
  const ResectionOptions& options() const { return options_; }

 private:
  const FloorPlan& map_;
  const SemanticMcl& filter_;
  ResectionOptions options_;
  AugmentedMcl fit_;
  int frames_since_seed_ = 0;
  int frames_since_check_ = 0;
  bool trigger_fired_ = false;  // this round's: the trigger's, not the periodic check's
  // accumulate: the last confirmed round's estimate, and each place that was ahead of it
  // with the advantage summed over the rounds it has been.
  std::optional<PoseEstimate> last_estimate_;
  std::vector<std::pair<PoseHypothesis, double>> leads_;  // each place ahead, its sum
  bool seeded_once_;
};

}  // namespace semloc
