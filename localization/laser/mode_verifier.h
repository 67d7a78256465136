// Verification of a laser MCL cloud's modes by scan matching in a sharp likelihood field.
//
// Two look-alike places (a point-symmetric corridor, rooms that differ by one table)
// score nearly the same in the filter's broad field (sigma_hit 0.2 m), so a cloud holding
// both lets resampling noise, not the scans, decide which survives. The cue that tells
// them apart is in the scans at a finer scale than a particle cloud tracks: each mode
// becomes a hypothesis whose pose is refined every scan by a pattern search over the last
// few scans (carried by the odometry) in a sharp field, and which sums the sharp field's
// log-likelihood of every scan at its refined pose. When a hypothesis leads the one the
// cloud reports by more than `decide_nats` over the scans both have seen, the cloud is
// moved to it (LaserMcl::MoveHeaviestMode: that cluster's particles go there, the other
// modes stay).
// The verifier keeps a hypothesis after the cloud has dropped it, which is what lets it
// overrule resampling.
#pragma once

#include <cmath>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "core/messages.h"
#include "localization/laser/laser_mcl.h"

namespace semloc {

struct ModeVerifierOptions {
  bool enabled = false;
  double sigma_hit_m = 0.05;        // of the sharp field
  // Beams per scan and the independent beams they count as; 0: the filter's.
  int max_beams = 0;
  double independent_beams = 0;
  int window_scans = 10;            // the scans a hypothesis's pose is refined over
  double min_mass = 0.05;           // a cloud mode at least this heavy becomes a hypothesis
  // A hypothesis's first scans score where it was born more than the place it tracks:
  // they are left out of its comparisons.
  int burn_in_scans = 10;
  int min_shared_scans = 10;        // scans two hypotheses must share (after burn-in) to compare
  // Lead over the cloud's mode that moves the cloud. The sharp field's beams err together
  // more than the broad field's, so its sums are overconfident: at ln 99 the verifier
  // moved `semloc run`'s corridor cloud to wrong places in 2 of 5 seeds; 3 ln 99 did not.
  double decide_nats = 3 * std::log(99.0);
  double drop_nats = 4 * std::log(99.0);  // a hypothesis this far behind another is dropped
  int max_hypotheses = 8;
  double separation_m = 1.0;  // a cloud mode nearer than this to a hypothesis is that hypothesis
  double reseed_radius_m = 0.2, reseed_half_angle_rad = 0.05;  // the cloud moved to a hypothesis

  // Ceres' pattern: false, and *error says which constraint, when an option is out of
  // its domain.
  bool IsValid(std::string* error) const;
};

class ModeVerifier {
 public:
  struct Hypothesis {
    PoseHypothesis pose;         // refined, at the last scan observed
    std::vector<double> scores;  // sharp-field log-likelihood of each scan since its birth
    long born = 0;               // index of its first scan
  };

  // For `mcl`'s grid and beams (the filter itself is passed to Observe). Throws
  // std::invalid_argument when !options.IsValid().
  ModeVerifier(const LaserMcl& mcl, const ModeVerifierOptions& options);
  // Forgets every hypothesis and scan (at every (re)initialisation of the cloud).
  void Reset();
  // After the cloud's update and resampling for `scan`, taken at odometry `odom`: tracks
  // the hypotheses, adds the cloud's new modes, and moves the cloud when one overrules
  // its mode. Returns true when the cloud was moved. A scan without a valid beam only
  // carries the hypotheses along.
  bool Observe(const LaserScan& scan, const OdomSample& odom, LaserMcl* mcl);
  const std::vector<Hypothesis>& hypotheses() const { return hypotheses_; }

 private:
  struct Scan {
    LaserMcl::ScanBeams beams;
    OdomSample odom;
  };
  // Sum over the window of the sharp log-likelihood of each scan, at the pose the odometry
  // carries `pose` (at odometry carried_) back to.
  double WindowScore(const PoseHypothesis& pose) const;
  void Refine(PoseHypothesis* pose, double step_m, double step_rad) const;
  double ScanScore(const Scan& s, const PoseHypothesis& pose) const;
  // Sum of a's scores minus b's over the scans both have seen after their burn-in, and
  // how many those are.
  double Lead(const Hypothesis& a, const Hypothesis& b, int* shared) const;
  int Nearest(const PoseHypothesis& p) const;  // hypothesis within separation, or -1

  ModeVerifierOptions options_;
  int max_beams_;              // options' or the filter's
  double independent_beams_;
  LikelihoodField sharp_;
  std::deque<Scan> window_;               // each scan with the odometry it was taken at
  std::optional<OdomSample> carried_;     // the odometry the hypotheses' poses are at
  std::vector<Hypothesis> hypotheses_;
  long scans_ = 0;
};

}  // namespace semloc
