// ReadAhead (core/read_ahead.h): the source's frames in order with their truths, the
// source's exception after the frames before it, and no hang when dropped part-way.
#include "core/read_ahead.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace semloc {
namespace {

// Frames 0 .. n-1 (t = index / 10, one odometry sample each); throws at frame `fail`.
class CountingSource : public FrameSource {
 public:
  CountingSource(int n, int fail = -1) : n_(n), fail_(fail) {}
  bool Next(SensorFrame* frame) override {
    if (k_ == fail_) throw std::runtime_error("damaged at frame " + std::to_string(k_));
    if (k_ >= n_) return false;
    *frame = SensorFrame{};
    frame->index = k_;
    frame->t = k_ / 10.0;
    frame->odom.push_back({frame->t, static_cast<double>(k_), 0, 0});
    ++k_;
    return true;
  }
  int produced() const { return k_; }

 private:
  int n_, fail_, k_ = 0;
};

TEST(ReadAhead, GivesTheSourcesFramesInOrderWithTheirTruths) {
  CountingSource source(1000);
  ReadAhead ahead(&source, [&] {
    GroundTruthPose p;
    p.t = source.produced();  // read on the reading thread, right after its frame
    return p;
  }, 3);
  SensorFrame f;
  for (int k = 0; k < 1000; ++k) {
    ASSERT_TRUE(ahead.Next(&f));
    EXPECT_EQ(f.index, k);
    EXPECT_EQ(f.odom.at(0).x, k);
    EXPECT_EQ(ahead.truth().t, k + 1);
  }
  EXPECT_FALSE(ahead.Next(&f));
  EXPECT_FALSE(ahead.Next(&f));  // and stays at the end
}

TEST(ReadAhead, RethrowsTheSourcesErrorAfterTheFramesBeforeIt) {
  CountingSource source(100, 7);
  ReadAhead ahead(&source);
  SensorFrame f;
  for (int k = 0; k < 7; ++k) ASSERT_TRUE(ahead.Next(&f));
  EXPECT_THROW(
      try { ahead.Next(&f); } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "damaged at frame 7");
        throw;
      },
      std::runtime_error);
}

TEST(ReadAhead, HoldsAtMostDepthFramesAndStopsWhenDropped) {
  CountingSource source(1000000);
  {
    ReadAhead ahead(&source, {}, 2);
    SensorFrame f;
    ASSERT_TRUE(ahead.Next(&f));
    // The reader waits with at most 2 ready (and one in hand): far from the million.
  }  // destroyed mid-stream: joins without reading the rest
  EXPECT_LE(source.produced(), 1 + 2 + 1);
}

}  // namespace
}  // namespace semloc
