// semloc run --video / --dump-particles and semloc video, end to end on the room.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "test_util.h"

namespace semloc {
namespace {

namespace fs = std::filesystem;
using semloc::testing::Semloc;
using semloc::testing::Slurp;

class VideoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = semloc::testing::FreshTempDir("semloc_video_test");
    std::ofstream(dir_ / "room.yaml") << semloc::testing::RoomScenarioYaml();
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// Pixels of (B, G, R) within 30 levels, in the image's rectangle r.
int CountColour(const cv::Mat& img, const cv::Rect& r, cv::Vec3b bgr) {
  int n = 0;
  for (int y = r.y; y < r.y + r.height; ++y)
    for (int x = r.x; x < r.x + r.width; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      if (std::abs(p[0] - bgr[0]) < 30 && std::abs(p[1] - bgr[1]) < 30 && std::abs(p[2] - bgr[2]) < 30) ++n;
    }
  return n;
}

TEST_F(VideoTest, ARunsVideoShowsItsFramesAndLeavesTheResultsAsTheyWere) {
  std::string out;
  const std::string room = (dir_ / "room.yaml").string();
  ASSERT_EQ(Semloc("run " + room + " -o " + (dir_ / "plain").string() + " -q", dir_, &out), 0) << out;
  ASSERT_EQ(Semloc("run " + room + " -o " + (dir_ / "v").string() + " -q --video --dump-particles --video-fps 10", dir_,
                   &out), 0) << out;
  // Recording the particles does not touch the filter: the same results, byte for byte.
  for (const char* f : {"estimate.tum", "errors.csv", "estimate_covariance.csv"})
    EXPECT_EQ(Slurp(dir_ / "plain" / f), Slurp(dir_ / "v" / f)) << f;
  // 6 s of run at 10 frames/s, 1280x720.
  cv::VideoCapture cap((dir_ / "v" / "video.mp4").string());
  ASSERT_TRUE(cap.isOpened());
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_WIDTH), 1280);
  EXPECT_EQ(cap.get(cv::CAP_PROP_FRAME_HEIGHT), 720);
  EXPECT_NEAR(cap.get(cv::CAP_PROP_FRAME_COUNT), 60, 2);
  cv::Mat first;
  ASSERT_TRUE(cap.read(first));
  // After the fact, from the dump: a still at 3 s, and a 2-second video.
  ASSERT_EQ(Semloc("video " + (dir_ / "v").string() + " --still 3 -o " + (dir_ / "still.png").string(), dir_, &out), 0)
      << out;
  const cv::Mat still = cv::imread((dir_ / "still.png").string(), cv::IMREAD_COLOR);
  ASSERT_EQ(still.size(), cv::Size(1280, 720));
  const cv::Rect map(0, 0, 900, 600);
  EXPECT_GT(CountColour(still, map, {178, 114, 0}), 20);  // the truth, Okabe-Ito blue
  EXPECT_GT(CountColour(still, map, {0, 94, 213}), 20);   // the localized estimate, vermillion
  EXPECT_GT(CountColour(still, map, {30, 105, 210}), 10);  // a ray to the door (the door's class colour)
  EXPECT_GT(CountColour(still, cv::Rect(900, 0, 380, 190), {0, 0, 0}), 50);  // the text column
  ASSERT_EQ(Semloc("video " + (dir_ / "v").string() + " --duration 2 --fps 15 -o " + (dir_ / "short.mp4").string(), dir_,
                   &out), 0) << out;
  cv::VideoCapture short_cap((dir_ / "short.mp4").string());
  EXPECT_NEAR(short_cap.get(cv::CAP_PROP_FRAME_COUNT), 30, 2);
}

TEST_F(VideoTest, ADamagedOrMissingDumpIsAClearError) {
  std::string out;
  EXPECT_EQ(Semloc("video " + dir_.string(), dir_, &out), 2);
  EXPECT_NE(out.find("particles.bin: cannot read"), std::string::npos) << out;
  ASSERT_EQ(Semloc("run " + (dir_ / "room.yaml").string() + " -o " + (dir_ / "v").string() + " -q --dump-particles",
                   dir_, &out), 0) << out;
  const std::string dump = Slurp(dir_ / "v" / "particles.bin");
  ASSERT_GT(dump.size(), 1000u);
  std::ofstream(dir_ / "v" / "particles.bin", std::ios::binary) << dump.substr(0, dump.size() / 2);
  EXPECT_EQ(Semloc("video " + (dir_ / "v").string(), dir_, &out), 2);
  EXPECT_NE(out.find("particles.bin: ends inside"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "v" / "video.mp4"));
  std::ofstream(dir_ / "v" / "particles.bin", std::ios::binary) << "not a dump";
  EXPECT_EQ(Semloc("video " + (dir_ / "v").string(), dir_, &out), 2);
  EXPECT_NE(out.find("not a semloc particle dump"), std::string::npos) << out;
}

}  // namespace
}  // namespace semloc
