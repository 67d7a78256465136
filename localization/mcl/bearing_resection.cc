#include "localization/mcl/bearing_resection.h"

#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "core/angles.h"
#include "core/error.h"
#include "core/geometry2d.h"

namespace semloc {

std::optional<Eigen::Vector3d> ResectBearings(const std::vector<Eigen::Vector2d>& points,
                                              const std::vector<double>& bearings, double degenerate_ratio) {
  const int k = static_cast<int>(points.size());
  if (k < 3 || bearings.size() != points.size()) return std::nullopt;
  Eigen::MatrixXd a(std::max(k, 4), 4);
  a.setZero();  // three bearings: a zero fourth row, the same null vector
  for (int i = 0; i < k; ++i) {
    const double ca = std::cos(bearings[i]), sa = std::sin(bearings[i]);
    const Eigen::Vector2d& m = points[i];
    a.row(i) << m.x() * sa - m.y() * ca, m.x() * ca + m.y() * sa, -sa, -ca;  // (c, s, u, v)
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeFullV);
  const Eigen::Vector4d sv = svd.singularValues();
  if (!(sv[2] > degenerate_ratio * sv[0])) return std::nullopt;  // a family of poses fits
  Eigen::Vector4d n = svd.matrixV().col(3);
  const double scale = std::hypot(n[0], n[1]);
  if (!(scale > 1e-12)) return std::nullopt;
  n /= scale;
  const double x = n[2] * n[0] + n[3] * n[1], y = n[2] * n[1] - n[3] * n[0];
  // (c, s, u, v) and its negative fit alike: the same position, headings pi apart. The
  // one that sees the points ahead along their bearings.
  double ahead = 0;
  for (int i = 0; i < k; ++i) {
    const double th = std::atan2(n[1], n[0]) + bearings[i];
    ahead += std::cos(th) * (points[i].x() - x) + std::sin(th) * (points[i].y() - y);
  }
  const double theta = std::atan2(n[1], n[0]) + (ahead < 0 ? kPi : 0.0);
  for (int i = 0; i < k; ++i) {
    const Eigen::Vector2d d = points[i] - Eigen::Vector2d(x, y);
    if (std::cos(theta + bearings[i]) * d.x() + std::sin(theta + bearings[i]) * d.y() <= 0) return std::nullopt;
  }
  return Eigen::Vector3d(x, y, WrapAngle(theta));
}

bool ResectionOptions::IsValid(std::string* error) const {
  auto fail = [error](const char* constraint) { return ViolatedConstraint(error, "resection", constraint); };
  if (max_candidates < 1) return fail("max_candidates >= 1");
  if (refit_candidates < 0) return fail("refit_candidates >= 0");
  if (!(refit_gate_rad > 0) || !std::isfinite(refit_gate_rad)) return fail("refit_gate_rad > 0");
  if (modes < 1) return fail("modes >= 1");
  if (!(min_separation_m >= 0) || !std::isfinite(min_separation_m)) return fail("min_separation_m >= 0");
  if (!(min_separation_rad >= 0) || !std::isfinite(min_separation_rad)) return fail("min_separation_rad >= 0");
  if (!(radius_m > 0) || !std::isfinite(radius_m)) return fail("radius_m > 0");
  if (!(half_angle_rad >= 0 && half_angle_rad <= kPi)) return fail("half_angle_rad in [0, pi]");
  if (!(trigger > 0 && trigger < 1)) return fail("trigger in (0, 1)");
  if (!(alpha_slow > 0 && alpha_slow < alpha_fast && alpha_fast <= 1)) return fail("0 < alpha_slow < alpha_fast <= 1");
  if (cooldown_frames < 0) return fail("cooldown_frames >= 0");
  if (check_frames < 0) return fail("check_frames >= 0");
  if (!(confirm_nats >= 0) || !std::isfinite(confirm_nats)) return fail("confirm_nats >= 0");
  if (!(lost_fraction > 0 && lost_fraction <= 1)) return fail("lost_fraction in (0, 1]");
  return true;
}

BearingRelocalizer::BearingRelocalizer(const FloorPlan& map, const SemanticMcl& filter,
                                       const ResectionOptions& options, bool seed_at_start)
    : map_(map),
      filter_(filter),
      options_(CheckedOptions(options)),
      fit_(options.alpha_slow, options.alpha_fast),
      seeded_once_(!seed_at_start) {}

std::vector<PoseHypothesis> BearingRelocalizer::Hypotheses(const std::vector<BearingObservation>& z) const {
  // The map's objects by class; the bearings of a class the map has.
  std::map<std::string, std::vector<Eigen::Vector2d>> objects;
  for (const MapObject& o : map_.objects) objects[o.class_name].emplace_back(o.x, o.y);
  std::vector<int> known;
  for (size_t k = 0; k < z.size(); ++k)
    if (objects.count(z[k].class_name)) known.push_back(static_cast<int>(k));
  if (known.size() < 3) return {};
  auto count = [&](int k) { return static_cast<double>(objects.at(z[k].class_name).size()); };
  // At most kMaxBearings of them, those of the rarest classes (a frame of many false
  // positives must not make the triplets below grow as its cube).
  constexpr size_t kMaxBearings = 40;
  std::stable_sort(known.begin(), known.end(), [&](int p, int q) { return count(p) < count(q); });
  if (known.size() > kMaxBearings) known.resize(kMaxBearings);
  std::sort(known.begin(), known.end());
  // Triplets of bearings, those with the fewest object triples first (rare classes pin the
  // pose down with few candidates), ties in index order: a fixed order, so the cap on
  // candidates cuts the same ones every time.
  struct Triplet {
    int a, b, c;
    double combinations;
  };
  std::vector<Triplet> triplets;
  for (size_t i = 0; i < known.size(); ++i)
    for (size_t j = i + 1; j < known.size(); ++j)
      for (size_t l = j + 1; l < known.size(); ++l) {
        const int a = known[i], b = known[j], c = known[l];
        triplets.push_back({a, b, c, count(a) * count(b) * count(c)});
      }
  std::stable_sort(triplets.begin(), triplets.end(),
                   [](const Triplet& p, const Triplet& q) { return p.combinations < q.combinations; });
  const double range = filter_.options().max_range_m, span = 2 * range;
  struct Candidate {
    Eigen::Vector3d pose;
    double score;
  };
  std::vector<Candidate> candidates;
  int resected = 0;
  // One triple of objects for the triplet's bearings; false once the cap is reached.
  auto resect = [&](const Triplet& t, const Eigen::Vector2d& pa, const Eigen::Vector2d& pb, const Eigen::Vector2d& pc) {
    if (resected >= options_.max_candidates) return false;
    // Three distinct objects that one place can see within range of all.
    if (pa == pb || pb == pc || pa == pc) return true;
    if ((pa - pb).norm() > span || (pb - pc).norm() > span || (pa - pc).norm() > span) return true;
    ++resected;
    const auto pose = ResectBearings({pa, pb, pc}, {z[t.a].bearing_rad, z[t.b].bearing_rad, z[t.c].bearing_rad});
    if (!pose) return true;
    const Eigen::Vector2d p = pose->head<2>();
    if ((pa - p).norm() > range || (pb - p).norm() > range || (pc - p).norm() > range) return true;
    if (!InsideWorld(map_, p, 0.0)) return true;
    candidates.push_back({*pose, filter_.LogLikelihood(z, pose->x(), pose->y(), pose->z())});
    return true;
  };
  bool more = true;
  for (size_t i = 0; i < triplets.size() && more; ++i) {
    const Triplet& t = triplets[i];
    for (const Eigen::Vector2d& pa : objects.at(z[t.a].class_name))
      for (const Eigen::Vector2d& pb : objects.at(z[t.b].class_name))
        for (const Eigen::Vector2d& pc : objects.at(z[t.c].class_name)) more = more && resect(t, pa, pb, pc);
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& p, const Candidate& q) { return p.score > q.score; });
  // The strongest candidates refitted to all the frame's bearings: each bearing matched
  // to its best same-class object in range at the candidate (the filter's association)
  // when within refit_gate_rad, then resected together, twice; the refit replaces the
  // candidate when it scores higher.
  const int refits = std::min<int>(static_cast<int>(candidates.size()), options_.refit_candidates);
  for (int r = 0; r < refits; ++r) {
    Candidate& c = candidates[static_cast<size_t>(r)];
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<Eigen::Vector2d> points;
      std::vector<double> bearings;
      for (const int k : known) {
        double best = options_.refit_gate_rad;
        const Eigen::Vector2d* match = nullptr;
        for (const Eigen::Vector2d& m : objects.at(z[k].class_name)) {
          if ((m - c.pose.head<2>()).norm() > range) continue;
          const double e = std::abs(AngleDiff(std::atan2(m.y() - c.pose.y(), m.x() - c.pose.x()) - c.pose.z(), z[k].bearing_rad));
          if (e < best) best = e, match = &m;
        }
        if (match) points.push_back(*match), bearings.push_back(z[k].bearing_rad);
      }
      const auto refit = ResectBearings(points, bearings);
      if (!refit || !InsideWorld(map_, refit->head<2>(), 0.0)) break;
      const double score = filter_.LogLikelihood(z, refit->x(), refit->y(), refit->z());
      if (!(score > c.score)) break;
      c = {*refit, score};
    }
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& p, const Candidate& q) { return p.score > q.score; });
  std::vector<PoseHypothesis> modes;
  for (const Candidate& c : candidates) {
    bool near = false;
    for (const PoseHypothesis& m : modes) {
      near |= std::hypot(m.x - c.pose.x(), m.y - c.pose.y()) < options_.min_separation_m &&
              std::abs(AngleDiff(m.theta, c.pose.z())) < options_.min_separation_rad;
    }
    if (near) continue;
    modes.push_back({c.pose.x(), c.pose.y(), c.pose.z(), c.score});
    if (static_cast<int>(modes.size()) >= options_.modes) break;
  }
  if (modes.empty()) return modes;
  const double best = modes.front().weight;
  double total = 0;
  for (PoseHypothesis& m : modes) total += m.weight = std::exp(m.weight - best);
  for (PoseHypothesis& m : modes) m.weight /= total;
  return modes;
}

bool BearingRelocalizer::ShouldSeed(double mean_bearing_likelihood) {
  if (!seeded_once_) return trigger_fired_ = true;
  fit_.Observe(mean_bearing_likelihood);
  ++frames_since_seed_;
  ++frames_since_check_;
  trigger_fired_ = frames_since_seed_ > options_.cooldown_frames && fit_.InjectionProbability() > options_.trigger;
  return trigger_fired_ || (options_.check_frames > 0 && frames_since_check_ >= options_.check_frames);
}

bool BearingRelocalizer::Confirmed(const PoseEstimate& now, double ll_now, const std::vector<PoseHypothesis>& modes,
                                   const std::vector<double>& ll) {
  if (modes.empty()) return true;
  if (!(ll_now >= ll[0] - options_.confirm_nats)) return false;  // the round alone (false for NaN)
  if (!options_.accumulate) return true;
  std::vector<std::pair<PoseHypothesis, double>> leads;
  std::vector<char> taken(leads_.size(), 0);
  double most = 0;
  for (size_t k = 0; k < modes.size(); ++k) {
    const double advantage = ll[k] - ll_now;
    if (!(advantage > 0)) continue;
    double sum = advantage;
    for (size_t p = 0; p < leads_.size(); ++p) {
      if (taken[p]) continue;
      // The place as the estimate has moved since the last round.
      const PoseHypothesis carried = ApplyOdometry(leads_[p].first, {0, last_estimate_->x, last_estimate_->y,
                                                                     last_estimate_->theta},
                                                   {0, now.x, now.y, now.theta});
      if (std::hypot(carried.x - modes[k].x, carried.y - modes[k].y) < options_.min_separation_m &&
          std::abs(AngleDiff(carried.theta, modes[k].theta)) < options_.min_separation_rad) {
        sum += leads_[p].second;
        taken[p] = 1;
        break;
      }
    }
    leads.emplace_back(modes[k], sum);
    most = std::max(most, sum);
  }
  leads_ = std::move(leads);
  last_estimate_ = now;
  return most <= options_.confirm_nats;
}

void BearingRelocalizer::Seeded(bool reseeded) {
  frames_since_check_ = 0;
  if (reseeded) leads_.clear(), last_estimate_.reset();
  if (!reseeded && !trigger_fired_) return;
  seeded_once_ = true;
  frames_since_seed_ = 0;
  fit_.Reset();
}

}  // namespace semloc
