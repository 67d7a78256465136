// The relocalizer's schedule and fusion with a scripted predictor: when it asks, with
// which scans, how the answers' modes are carried to the round's last scan and weighed,
// which scene wins, and when a kidnap starts a new round.
#include "localization/laser/relocalizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/angles.h"

namespace semloc {
namespace {

LaserScan ScanAt(double t) {
  LaserScan s;
  s.t = t;
  s.ranges = {1.0f};
  return s;
}

// Drives a relocalizer with scans at 10 Hz while the robot turns at 0.5 rad/s and
// drives 0.2 m/s forward; `likelihood(k)` is the filter's per-beam fit after scan k.
struct Drive {
  std::vector<std::vector<double>> asked;  // each query's scan times
  std::vector<int> answer_scene;           // the scripted answers' scenes, in order
  std::vector<OdomSample> odom;

  Relocalizer::Predictor Predictor() {
    return [this](const std::vector<const LaserScan*>& scans) {
      std::vector<double> t;
      for (const LaserScan* s : scans) t.push_back(s->t);
      const int q = static_cast<int>(asked.size());
      asked.push_back(t);
      RelocPrediction p;
      p.scene = q < static_cast<int>(answer_scene.size()) ? answer_scene[q] : 0;
      p.scene_probabilities = {p.scene == 0 ? 0.8 : 0.2, p.scene == 0 ? 0.2 : 0.8};
      // Two modes, the second light: (q, 1) and (q, -1), heading q / 10.
      p.modes = {{1.0 * q, 1.0, 0.1 * q, 0.75}, {1.0 * q, -1.0, 0.1 * q, 0.25}};
      p.x = p.modes[0].x, p.y = p.modes[0].y, p.theta = p.modes[0].theta;
      return p;
    };
  }
  OdomSample OdomAt(int k) const {
    const double t = k / 10.0, th = 0.5 * t;
    return {t, 0.2 * t, 0.0, th};  // x advances in the odometry frame (any consistent motion)
  }
};

TEST(Relocalizer, AsksOnTheScheduleAndCarriesEveryModeToTheLastQuery) {
  Drive d;
  RelocalizerOptions o;
  o.scans = 3, o.queries = 3, o.query_every_scans = 5, o.min_mode_weight = 0.1;
  Relocalizer r(d.Predictor(), o);
  std::optional<Relocalizer::Round> round;
  int done_at = -1;
  for (int k = 0; k < 40 && !round; ++k) {
    round = r.Observe(ScanAt(k / 10.0), d.OdomAt(k), 0.5);
    if (round) done_at = k;
  }
  ASSERT_TRUE(round);
  EXPECT_EQ(done_at, 12);  // queries at scans 2, 7 and 12
  ASSERT_EQ(d.asked.size(), 3u);
  EXPECT_EQ(d.asked[0], (std::vector<double>{0.0, 0.1, 0.2}));  // the newest 3 scans, oldest first
  EXPECT_EQ(d.asked[2], (std::vector<double>{1.0, 1.1, 1.2}));
  EXPECT_EQ(round->query_scans, (std::vector<int>{2, 7, 12}));
  EXPECT_TRUE(round->first);
  EXPECT_TRUE(round->in_map);
  EXPECT_EQ(round->scene, 0);
  // Every query's two modes, each carried by the odometry from its scan to scan 12, each
  // weight divided by the three queries.
  ASSERT_EQ(round->modes.size(), 6u);
  double total = 0;
  for (size_t i = 0; i < round->modes.size(); ++i) {
    const int q = static_cast<int>(i / 2);
    const PoseHypothesis at_query{1.0 * q, i % 2 ? -1.0 : 1.0, 0.1 * q, i % 2 ? 0.25 : 0.75};
    const PoseHypothesis expected = ApplyOdometry(at_query, d.OdomAt(round->query_scans[q]), d.OdomAt(12));
    EXPECT_NEAR(round->modes[i].x, expected.x, 1e-12) << i;
    EXPECT_NEAR(round->modes[i].y, expected.y, 1e-12) << i;
    EXPECT_NEAR(round->modes[i].theta, expected.theta, 1e-12) << i;
    EXPECT_NEAR(round->modes[i].weight, expected.weight / 3, 1e-12) << i;
    total += round->modes[i].weight;
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  // The last query's modes are at its own scan: carried by no motion.
  EXPECT_NEAR(round->modes[4].x, 2.0, 1e-12);
  EXPECT_FALSE(r.in_round());
  // No second round while the scans fit.
  for (int k = 13; k < 200; ++k) EXPECT_FALSE(r.Observe(ScanAt(k / 10.0), d.OdomAt(k), 0.5)) << k;
  EXPECT_EQ(d.asked.size(), 3u);
}

TEST(Relocalizer, TheScenesOfEveryAnswerDecideAndOtherScenesAnswersAreNoSeeds) {
  RelocalizerOptions o;
  o.scans = 1, o.queries = 3, o.query_every_scans = 1;
  {
    Drive d;
    d.answer_scene = {1, 0, 0};  // the first says scene 1, the others scene 0
    Relocalizer r(d.Predictor(), o);
    std::optional<Relocalizer::Round> round;
    for (int k = 0; !round; ++k) round = r.Observe(ScanAt(k / 10.0), d.OdomAt(k), 0.5);
    EXPECT_EQ(round->scene, 0);
    EXPECT_TRUE(round->in_map);
    EXPECT_EQ(round->modes.size(), 4u);  // the scene-1 answer's modes are places in another map
  }
  {
    Drive d;
    d.answer_scene = {1, 1, 0};
    Relocalizer r(d.Predictor(), o);
    std::optional<Relocalizer::Round> round;
    for (int k = 0; !round; ++k) round = r.Observe(ScanAt(k / 10.0), d.OdomAt(k), 0.5);
    EXPECT_EQ(round->scene, 1);
    EXPECT_FALSE(round->in_map);  // the filter's map is scene 0: no guess
    EXPECT_TRUE(round->modes.empty());
  }
}

TEST(Relocalizer, AKidnapStartsANewRoundAfterTheCooldown) {
  Drive d;
  RelocalizerOptions o;
  o.scans = 2, o.queries = 1, o.cooldown_scans = 30, o.trigger = 0.5;
  Relocalizer r(d.Predictor(), o);
  int k = 0;
  std::optional<Relocalizer::Round> round;
  for (; !round; ++k) round = r.Observe(ScanAt(k / 10.0), d.OdomAt(k), 0.5);
  EXPECT_EQ(k, 2);  // the start-up round at the second scan
  // The fit holds for 10 scans, then collapses: within the cooldown nothing happens,
  // then a new round.
  int second = -1;
  for (int j = 0; j < 60 && second < 0; ++j, ++k) {
    if (auto next = r.Observe(ScanAt(k / 10.0), d.OdomAt(k), j < 10 ? 0.5 : 1e-4)) {
      second = j;
      EXPECT_FALSE(next->first);
    }
  }
  EXPECT_EQ(second, 30);  // the 31st scan after the round: scans_since_round > cooldown
  EXPECT_EQ(d.asked.size(), 2u);
}

TEST(Relocalizer, StartedFromAPriorItWaitsForAKidnap) {
  Drive d;
  RelocalizerOptions o;
  o.scans = 1, o.cooldown_scans = 0;
  Relocalizer r(d.Predictor(), o, /*start_round=*/false);
  for (int k = 0; k < 20; ++k) EXPECT_FALSE(r.Observe(ScanAt(k / 10.0), d.OdomAt(k), 0.5));
  EXPECT_TRUE(d.asked.empty());
  std::optional<Relocalizer::Round> round;
  for (int k = 20; k < 40 && !round; ++k) round = r.Observe(ScanAt(k / 10.0), d.OdomAt(k), 1e-4);
  ASSERT_TRUE(round);
  EXPECT_FALSE(round->first);
}

TEST(Relocalizer, OptionsValidateThemselves) {
  RelocalizerOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.queries = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error, "Violated constraint: reloc.queries >= 1");
  Drive d;
  EXPECT_THROW(Relocalizer(d.Predictor(), o), std::invalid_argument);
  EXPECT_THROW(Relocalizer(nullptr, RelocalizerOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace semloc
