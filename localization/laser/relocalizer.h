// Global relocalization of the laser filter (seed 2's kidnapped robot): when to ask a
// pose predictor (Relocation-Net, localization/reloc/), how to combine its answers, and
// where to seed the filter. `semloc run` and `semloc reloc eval` both drive the laser
// filter through this one class (inside Pipeline), so every option means the same in both.
//
// A round of queries starts at the first scan (global initialisation) and whenever the
// scans stop fitting the map: AMCL's short- against long-term average of the per-beam
// likelihood, w_fast < (1 - trigger) w_slow, at least cooldown_scans after the last
// round. In a round the predictor is asked `queries` times, query_every_scans scans
// apart, each time with the newest `scans` scans; the first query as soon as that many
// have arrived. When the last has answered, the round's scene is the one the answers
// favour together (FusedScene); the modes of every answer in that scene (SeedingModes),
// carried by the odometry from their query's scan to the last, each weight divided by
// the number of queries, are where the filter is seeded. One query is the seed's
// protocol; several, 1 s apart, and the mode verifier are this project's (docs/relocation.md).
// Answers in another scene than the filter's map are no guess.
#pragma once

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/messages.h"
#include "localization/mcl/particles.h"

namespace semloc {

// A predictor's answer to one query.
struct RelocPrediction {
  double x = 0, y = 0, theta = 0;           // the strongest mode
  int scene = 0;                            // the most probable scene
  std::vector<double> scene_probabilities;  // of every scene, in the predictor's order
  std::vector<PoseHypothesis> modes;        // strongest first, weights summing to 1 (one for K = 1)
};

// The modes worth seeding a filter around: those of weight >= min_weight (the strongest
// always), weights renormalised to sum to 1.
std::vector<PoseHypothesis> SeedingModes(const RelocPrediction& p, double min_weight);

// The scene that several predictions favour together: the largest sum of the logs of
// their class probabilities, among the scenes some prediction classified (a prediction's
// modes are places in its own scene). `predictions` must not be empty.
int FusedScene(const std::vector<RelocPrediction>& predictions);

struct RelocalizerOptions {
  int scans = 3;              // per query: the predictor's input (ScansForChannels)
  int queries = 1;            // per round
  int query_every_scans = 1;  // between a round's queries (semloc: 1 s of scans)
  int scene = 0;              // the filter's map among the predictor's scenes
  double min_mode_weight = 0.05;               // SeedingModes
  double radius_m = 2.0, half_angle_rad = 0.5;  // the seeding window around each mode
  // Kidnap detection: a new round when w_fast < (1 - trigger) w_slow.
  double trigger = 0.5;
  double alpha_slow = 0.05, alpha_fast = 0.5;
  int cooldown_scans = 30;    // no new round sooner after the last one ended
  double lost_fraction = 0.5; // share of the particles a later round re-seeds (the first: all)

  bool IsValid(std::string* error) const;  // "Violated constraint: reloc.queries >= 1"
};

class Relocalizer {
 public:
  using Predictor = std::function<RelocPrediction(const std::vector<const LaserScan*>&)>;

  // What a finished round found.
  struct Round {
    std::vector<RelocPrediction> predictions;  // every query's answer, in order
    std::vector<int> query_scans;              // the round's scan index (0: its first) of each query
    int scene = 0;                             // FusedScene of the answers
    bool in_map = false;                       // scene == options.scene: the modes are seeds
    std::vector<PoseHypothesis> modes;         // at the round's last scan; empty unless in_map
    bool first = false;                        // the start-up round (seed every particle)
  };

  // Throws std::invalid_argument when options are invalid or predictor is empty. With
  // start_round false (a filter started from a prior) the first round waits for a kidnap.
  Relocalizer(Predictor predictor, const RelocalizerOptions& options, bool start_round = true);

  // One scan with the odometry at its time and the filter's mean per-beam likelihood
  // after it (LaserMcl::mean_beam_likelihood). Returns the round that this scan finished.
  std::optional<Round> Observe(const LaserScan& scan, const OdomSample& odom, double mean_beam_likelihood);

  bool in_round() const { return in_round_; }
  const RelocalizerOptions& options() const { return options_; }

 private:
  Predictor predictor_;
  RelocalizerOptions options_;
  std::deque<LaserScan> recent_;  // the newest `scans` scans
  AugmentedMcl fit_;              // kidnap detector: slow / fast beam-likelihood averages
  bool in_round_ = true, started_ = false;
  int round_scan_ = 0, scans_since_round_ = 0;
  Round round_;
  std::vector<OdomSample> query_odom_;  // odometry at each query's scan
};

}  // namespace semloc
