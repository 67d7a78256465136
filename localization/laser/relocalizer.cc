#include "localization/laser/relocalizer.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/error.h"

namespace semloc {

std::vector<PoseHypothesis> SeedingModes(const RelocPrediction& p, double min_weight) {
  std::vector<PoseHypothesis> out;
  double total = 0;
  for (size_t k = 0; k < p.modes.size(); ++k) {
    if (k > 0 && p.modes[k].weight < min_weight) continue;
    out.push_back(p.modes[k]);
    total += p.modes[k].weight;
  }
  if (out.empty()) return {PoseHypothesis{p.x, p.y, p.theta, 1.0}};
  for (PoseHypothesis& h : out) h.weight = total > 0 ? h.weight / total : 1.0 / out.size();
  return out;
}

int FusedScene(const std::vector<RelocPrediction>& predictions) {
  const auto log_p = [&](int scene) {
    double sum = 0;
    for (const RelocPrediction& p : predictions) {
      const double q = scene < static_cast<int>(p.scene_probabilities.size()) ? p.scene_probabilities[scene] : 0.0;
      sum += std::log(std::max(q, 1e-300));
    }
    return sum;
  };
  int best = predictions.at(0).scene;
  double best_log_p = log_p(best);
  for (const RelocPrediction& p : predictions) {
    const double l = log_p(p.scene);
    if (l > best_log_p) best = p.scene, best_log_p = l;
  }
  return best;
}

bool RelocalizerOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* constraint) { return ViolatedConstraint(error, "reloc", constraint); };
  if (scans < 1) return fail("scans >= 1");
  if (queries < 1) return fail("queries >= 1");
  if (query_every_scans < 1) return fail("query_every_scans >= 1");
  if (scene < 0) return fail("scene >= 0");
  if (!(min_mode_weight >= 0 && min_mode_weight <= 1)) return fail("min_mode_weight in [0, 1]");
  if (!(radius_m >= 0) || !std::isfinite(radius_m)) return fail("radius_m >= 0");
  if (!(half_angle_rad >= 0) || !std::isfinite(half_angle_rad)) return fail("half_angle_rad >= 0");
  if (!(trigger >= 0 && trigger <= 1)) return fail("trigger in [0, 1]");
  if (!(alpha_slow > 0 && alpha_fast > alpha_slow && alpha_fast <= 1)) return fail("0 < alpha_slow < alpha_fast <= 1");
  if (cooldown_scans < 0) return fail("cooldown_scans >= 0");
  if (!(lost_fraction > 0 && lost_fraction <= 1)) return fail("lost_fraction in (0, 1]");
  return true;
}

Relocalizer::Relocalizer(Predictor predictor, const RelocalizerOptions& options, bool start_round)
    : predictor_(std::move(predictor)),
      options_(CheckedOptions(options)),
      fit_(options.alpha_slow, options.alpha_fast),
      in_round_(start_round),
      started_(!start_round) {
  if (!predictor_) throw std::invalid_argument("Relocalizer: no predictor");
  round_.first = start_round;
}

std::optional<Relocalizer::Round> Relocalizer::Observe(const LaserScan& scan, const OdomSample& odom,
                                                       double mean_beam_likelihood) {
  recent_.push_back(scan);
  while (static_cast<int>(recent_.size()) > options_.scans) recent_.pop_front();
  fit_.Observe(mean_beam_likelihood);
  ++scans_since_round_;
  if (!in_round_) {
    const bool lost = scans_since_round_ > options_.cooldown_scans && fit_.InjectionProbability() > options_.trigger;
    if (!lost) return std::nullopt;
    in_round_ = true;
    round_ = Round{};
    round_scan_ = 0;
    query_odom_.clear();
  }
  const int k = round_scan_++;
  if (static_cast<int>(recent_.size()) < options_.scans) return std::nullopt;
  const bool ask = round_.predictions.empty() || k - round_.query_scans.back() >= options_.query_every_scans;
  if (!ask) return std::nullopt;
  std::vector<const LaserScan*> scans;
  for (const LaserScan& s : recent_) scans.push_back(&s);
  round_.predictions.push_back(predictor_(scans));
  round_.query_scans.push_back(k);
  query_odom_.push_back(odom);
  if (static_cast<int>(round_.predictions.size()) < options_.queries) return std::nullopt;
  // The round is complete: the scene by every answer, the modes of those in it.
  Round done = std::move(round_);
  done.scene = FusedScene(done.predictions);
  done.in_map = done.scene == options_.scene;
  if (done.in_map) {
    for (size_t q = 0; q < done.predictions.size(); ++q) {
      if (done.predictions[q].scene != done.scene) continue;  // its modes are places in another map
      for (PoseHypothesis h : SeedingModes(done.predictions[q], options_.min_mode_weight)) {
        h = ApplyOdometry(h, query_odom_[q], odom);
        h.weight /= options_.queries;
        done.modes.push_back(h);
      }
    }
    fit_.Reset();
  }
  in_round_ = false;
  started_ = true;
  scans_since_round_ = 0;
  round_ = Round{};
  return done;
}

}  // namespace semloc
