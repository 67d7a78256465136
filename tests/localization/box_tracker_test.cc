// The box tracker: association, smoothing, the seam, coasting and deletion.
#include <gtest/gtest.h>

#include <cmath>

#include "core/angles.h"
#include "core/rng.h"
#include "localization/frontend/box_tracker.h"

namespace semloc {
namespace {

TEST(BoxTracker, AssociatesSmoothsAndHandlesTheSeam) {
  const EquirectCamera cam{1920, 960};
  TrackerOptions options;
  BoxTracker tracker(cam, options);
  Rng rng(1);
  double err_raw = 0, err_track = 0;
  int n = 0;
  for (int k = 0; k < 150; ++k) {
    const double t = k / 15.0;
    const double u_true = std::fmod(1800 + 60 * t, 1920);  // moving right across the seam at 60 px/s
    Detection d{"door", std::fmod(u_true + rng.Normal(10) + 1920, 1920), 480 + rng.Normal(10), 100, 200, 0.9};
    Detection other{"window", 600, 400, 80, 60, 0.8};
    tracker.Step(t, {d, other}, {Eigen::Vector2d(60, 0), std::nullopt});
    const auto confirmed = tracker.Confirmed();
    if (k < options.min_track_length - 1) {
      EXPECT_TRUE(confirmed.empty());
    }
    if (k >= 20) {
      ASSERT_EQ(confirmed.size(), 2u);
      for (const Track* tr : confirmed) {
        if (tr->class_name != "door") continue;
        err_track += std::abs(WrapPixels(tr->x[0] - u_true, 1920));
        err_raw += std::abs(WrapPixels(d.u - u_true, 1920));
        ++n;
      }
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_EQ(tracker.tracks().size(), 2u);  // one track each, through the seam
  EXPECT_LT(err_track, 0.5 * err_raw);     // the feature velocity lets the filter smooth the jitter
}

TEST(BoxTracker, CoastsThenDeletesAndRespectsTheThreeConditions) {
  const EquirectCamera cam{1920, 960};
  TrackerOptions options;
  options.max_missed_frames = 2;
  BoxTracker tracker(cam, options);
  const Detection d{"chair", 500, 500, 50, 50, 0.9};
  for (int k = 0; k < 3; ++k) tracker.Step(k / 15.0, {d}, {std::nullopt});
  ASSERT_EQ(tracker.tracks().size(), 1u);
  // Different label, far centre, different size: three new tracks, none associated.
  tracker.Step(3 / 15.0, {Detection{"table", 500, 500, 50, 50, 0.9}, Detection{"chair", 900, 500, 50, 50, 0.9},
                          Detection{"chair", 505, 500, 150, 50, 0.9}},
               {std::nullopt, std::nullopt, std::nullopt});
  EXPECT_EQ(tracker.tracks().size(), 4u);
  for (int k = 4; k < 8; ++k) tracker.Step(k / 15.0, {}, {});
  EXPECT_TRUE(tracker.tracks().empty());  // coasted 2 frames, then deleted
}

}  // namespace
}  // namespace semloc
