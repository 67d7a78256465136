#include "localization/laser/mode_verifier.h"

#include <algorithm>

#include "core/angles.h"
#include "core/error.h"

namespace semloc {
namespace {

LikelihoodFieldOptions SharpField(const LaserMclOptions& mcl, double sigma_hit_m) {
  LikelihoodFieldOptions f = mcl.field;
  f.sigma_hit_m = sigma_hit_m;
  return f;
}

}  // namespace

bool ModeVerifierOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* constraint) { return ViolatedConstraint(error, "verify", constraint); };
  auto positive = [](double v) { return v > 0 && std::isfinite(v); };
  if (!positive(sigma_hit_m)) return fail("sigma_hit_m > 0");
  if (max_beams < 0) return fail("max_beams >= 0");
  if (!(independent_beams >= 0) || !std::isfinite(independent_beams)) return fail("independent_beams >= 0");
  if (window_scans < 1) return fail("window_scans >= 1");
  if (!(min_mass >= 0 && min_mass <= 1)) return fail("min_mass in [0, 1]");
  if (burn_in_scans < 0) return fail("burn_in_scans >= 0");
  if (min_shared_scans < 1) return fail("min_shared_scans >= 1");
  if (!(decide_nats >= 0) || !std::isfinite(decide_nats)) return fail("decide_nats >= 0");
  if (!(drop_nats >= decide_nats) || !std::isfinite(drop_nats)) return fail("drop_nats >= decide_nats");
  if (max_hypotheses < 1) return fail("max_hypotheses >= 1");
  if (!positive(separation_m)) return fail("separation_m > 0");
  if (!positive(reseed_radius_m)) return fail("reseed_radius_m > 0");
  if (!(reseed_half_angle_rad >= 0) || !std::isfinite(reseed_half_angle_rad)) return fail("reseed_half_angle_rad >= 0");
  return true;
}

ModeVerifier::ModeVerifier(const LaserMcl& mcl, const ModeVerifierOptions& options)
    : options_(CheckedOptions(options)),
      max_beams_(options.max_beams > 0 ? options.max_beams : mcl.options().max_beams),
      independent_beams_(options.independent_beams > 0 ? options.independent_beams : mcl.options().independent_beams),
      sharp_(mcl.grid(), SharpField(mcl.options(), options.sigma_hit_m)) {}

void ModeVerifier::Reset() {
  window_.clear();
  hypotheses_.clear();
  carried_.reset();
}

double ModeVerifier::ScanScore(const Scan& s, const PoseHypothesis& pose) const {
  return s.beams.scale *
         sharp_.LogLikelihood(pose.x, pose.y, pose.theta, s.beams.ex.data(), s.beams.ey.data(),
                              static_cast<int>(s.beams.ex.size()));
}

double ModeVerifier::WindowScore(const PoseHypothesis& pose) const {
  double sum = 0;
  for (const Scan& s : window_) sum += ScanScore(s, ApplyOdometry(pose, *carried_, s.odom));
  return sum;
}

void ModeVerifier::Refine(PoseHypothesis* pose, double step_m, double step_rad) const {
  double best = WindowScore(*pose);
  while (step_m >= 0.005) {
    bool moved = false;
    for (int d = 0; d < 3; ++d) {
      for (double sign : {-1.0, 1.0}) {
        PoseHypothesis trial = *pose;
        if (d == 0) trial.x += sign * step_m;
        if (d == 1) trial.y += sign * step_m;
        if (d == 2) trial.theta = WrapAngle(trial.theta + sign * step_rad);
        const double score = WindowScore(trial);
        if (score > best) best = score, *pose = trial, moved = true;
      }
    }
    if (!moved) step_m /= 2, step_rad /= 2;
  }
}

double ModeVerifier::Lead(const Hypothesis& a, const Hypothesis& b, int* shared) const {
  const long first = std::max(a.born, b.born) + options_.burn_in_scans;
  const long end = a.born + static_cast<long>(a.scores.size());  // both end at the newest scan
  double lead = 0;
  for (long k = first; k < end; ++k) lead += a.scores[k - a.born] - b.scores[k - b.born];
  *shared = static_cast<int>(std::max(0L, end - first));
  return lead;
}

int ModeVerifier::Nearest(const PoseHypothesis& p) const {
  int best = -1;
  double best_d = options_.separation_m;
  for (size_t i = 0; i < hypotheses_.size(); ++i) {
    const PoseHypothesis& h = hypotheses_[i].pose;
    const double d = std::hypot(h.x - p.x, h.y - p.y);
    if (d < best_d && std::abs(AngleDiff(h.theta, p.theta)) < 0.5) best = static_cast<int>(i), best_d = d;
  }
  return best;
}

bool ModeVerifier::Observe(const LaserScan& scan, const OdomSample& odom, LaserMcl* mcl) {
  if (carried_) {
    for (Hypothesis& h : hypotheses_) h.pose = ApplyOdometry(h.pose, *carried_, odom);
  }
  carried_ = odom;
  Scan s{LaserMcl::Beams(scan, max_beams_, independent_beams_), odom};
  if (s.beams.ex.empty()) return false;
  window_.push_back(std::move(s));
  while (static_cast<int>(window_.size()) > options_.window_scans) window_.pop_front();
  const long index = scans_++;
  for (Hypothesis& h : hypotheses_) {
    Refine(&h.pose, 0.02, 0.01);
    h.scores.push_back(ScanScore(window_.back(), h.pose));
  }
  for (const PoseHypothesis& m : mcl->Modes(options_.min_mass)) {
    if (static_cast<int>(hypotheses_.size()) >= options_.max_hypotheses) break;
    if (Nearest(m) >= 0) continue;
    Hypothesis h{m, {}, index};
    Refine(&h.pose, 0.1, 0.05);
    h.scores.push_back(ScanScore(window_.back(), h.pose));
    hypotheses_.push_back(std::move(h));
  }
  // Merge hypotheses that refined onto one place (the younger goes), and drop those the
  // scans have ruled out against another.
  std::vector<char> gone(hypotheses_.size(), 0);
  for (size_t i = 0; i < hypotheses_.size(); ++i) {
    for (size_t j = 0; j < hypotheses_.size(); ++j) {
      if (i == j || gone[i] || gone[j]) continue;
      const PoseHypothesis &a = hypotheses_[i].pose, &b = hypotheses_[j].pose;
      if (j > i && std::hypot(a.x - b.x, a.y - b.y) < 0.25 && std::abs(AngleDiff(a.theta, b.theta)) < 0.1) {
        gone[j] = 1;
        continue;
      }
      int shared;
      const double lead = Lead(hypotheses_[i], hypotheses_[j], &shared);
      if (shared >= options_.min_shared_scans && lead > options_.drop_nats) gone[j] = 1;
    }
  }
  size_t kept = 0;
  for (size_t i = 0; i < hypotheses_.size(); ++i) {
    if (gone[i]) continue;
    if (kept != i) hypotheses_[kept] = std::move(hypotheses_[i]);
    ++kept;
  }
  hypotheses_.resize(kept);
  // The cloud's mode against the others.
  const PoseEstimate e = mcl->Estimate();
  const int at = Nearest({e.x, e.y, e.theta, 1});
  if (at < 0) return false;
  int best = -1;
  double best_lead = options_.decide_nats;
  for (size_t i = 0; i < hypotheses_.size(); ++i) {
    int shared;
    const double lead = Lead(hypotheses_[i], hypotheses_[at], &shared);
    if (shared >= options_.min_shared_scans && lead > best_lead) best = static_cast<int>(i), best_lead = lead;
  }
  if (best < 0) return false;
  mcl->MoveHeaviestMode(hypotheses_[best].pose, options_.reseed_radius_m, options_.reseed_half_angle_rad);
  return true;
}

}  // namespace semloc
