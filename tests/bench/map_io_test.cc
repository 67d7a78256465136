#include "core/map_io.h"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "bench/harness/maps.h"
#include "core/error.h"
#include "core/geometry2d.h"
#include "sim/sensors/laser_model.h"
#include "sim/world/collision_world.h"
#include "sim/world/scenario.h"
#include "test_util.h"

namespace semloc {
namespace {

namespace fs = std::filesystem;

fs::path TempDir(const std::string& name) { return semloc::testing::FreshTempDir("semloc_map_io_" + name); }

void WriteText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

std::string Yaml(const std::string& image, const std::string& extra = "") {
  return "image: " + image + "\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n" +
         "free_thresh: 0.196\n" + extra;
}

// A 4 x 2 grey image (row 0 is the map's top): values chosen around the thresholds.
// p = (255 - v) / 255: v = 0 -> 1.0 occupied; v = 89 -> 0.6510 > 0.65 occupied;
// v = 90 -> 0.6471 unknown; v = 205 -> 0.19608 > 0.196 unknown; v = 206 -> 0.19216 free;
// v = 254 -> free; v = 128 -> 0.498 unknown; v = 255 -> free.
cv::Mat ThresholdImage() {
  cv::Mat m(2, 4, CV_8U);
  const uint8_t v[8] = {0, 89, 90, 205, 206, 254, 128, 255};
  for (int i = 0; i < 8; ++i) m.at<uint8_t>(i / 4, i % 4) = v[i];
  return m;
}

TEST(MapIo, ThresholdsAndRowOrderAsMapServer) {
  MapServerParams p;
  p.image = "t.png";
  const OccupancyGrid g = DecodeMapImage(ThresholdImage(), p);
  ASSERT_EQ(g.width, 4);
  ASSERT_EQ(g.height, 2);
  // Image row 0 is grid row 1 (the top).
  EXPECT_EQ(g.at(0, 1), OccupancyGrid::kOccupied);
  EXPECT_EQ(g.at(1, 1), OccupancyGrid::kOccupied);
  EXPECT_EQ(g.at(2, 1), OccupancyGrid::kUnknown);
  EXPECT_EQ(g.at(3, 1), OccupancyGrid::kUnknown);
  EXPECT_EQ(g.at(0, 0), OccupancyGrid::kFree);
  EXPECT_EQ(g.at(1, 0), OccupancyGrid::kFree);
  EXPECT_EQ(g.at(2, 0), OccupancyGrid::kUnknown);
  EXPECT_EQ(g.at(3, 0), OccupancyGrid::kFree);
}

TEST(MapIo, ExactThresholdStaysOnMapServersSide) {
  // v = 204: p = 51 / 255 = 0.2 exactly as map_server computes it; with free_thresh 0.2
  // "p < free" is false -> unknown. v = 51: p = 0.8; with occupied_thresh 0.8 "p > occ"
  // is false -> unknown too.
  cv::Mat m(1, 2, CV_8U);
  m.at<uint8_t>(0, 0) = 204;
  m.at<uint8_t>(0, 1) = 51;
  MapServerParams p;
  p.free_thresh = 0.2;
  p.occupied_thresh = 0.8;
  const OccupancyGrid g = DecodeMapImage(m, p);
  EXPECT_EQ((255 - 204) / 255.0 < 0.2, false);
  EXPECT_EQ(g.at(0, 0), OccupancyGrid::kUnknown);
  EXPECT_EQ(g.at(1, 0), OccupancyGrid::kUnknown);
  m.at<uint8_t>(0, 0) = 205;  // 0.196 < 0.2: free
  m.at<uint8_t>(0, 1) = 50;   // 0.804 > 0.8: occupied
  const OccupancyGrid h = DecodeMapImage(m, p);
  EXPECT_EQ(h.at(0, 0), OccupancyGrid::kFree);
  EXPECT_EQ(h.at(1, 0), OccupancyGrid::kOccupied);
}

TEST(MapIo, NegateSwapsBlackAndWhite) {
  MapServerParams p;
  p.negate = true;
  const OccupancyGrid g = DecodeMapImage(ThresholdImage(), p);
  EXPECT_EQ(g.at(0, 1), OccupancyGrid::kFree);      // v = 0 -> p = 0
  EXPECT_EQ(g.at(1, 0), OccupancyGrid::kOccupied);  // v = 254 -> p = 0.996
  EXPECT_EQ(g.at(3, 0), OccupancyGrid::kOccupied);  // v = 255
  EXPECT_EQ(g.at(2, 1), OccupancyGrid::kUnknown);   // v = 90 -> p = 90 / 255 = 0.353
}

TEST(MapIo, RgbIsTheChannelMeanAndAlphaCountsInTrinary) {
  cv::Mat bgr(1, 2, CV_8UC3);
  bgr.at<cv::Vec3b>(0, 0) = {0, 0, 255};      // mean 85 -> p = 0.667 -> occupied
  bgr.at<cv::Vec3b>(0, 1) = {255, 255, 100};  // mean 203.3 -> p = 0.203 -> unknown
  MapServerParams p;
  const OccupancyGrid g = DecodeMapImage(bgr, p);
  EXPECT_EQ(g.at(0, 0), OccupancyGrid::kOccupied);
  EXPECT_EQ(g.at(1, 0), OccupancyGrid::kUnknown);
  cv::Mat bgra(1, 1, CV_8UC4, cv::Scalar(255, 255, 255, 0));  // mean 191.25 -> 0.25: unknown
  EXPECT_EQ(DecodeMapImage(bgra, p).at(0, 0), OccupancyGrid::kUnknown);
  p.mode = "scale";  // alpha left out of the mean, but a transparent pixel is unknown
  cv::Mat grey_scale(1, 1, CV_8U, cv::Scalar(128));  // p = 0.498: 1 + 98 * 0.6653 = 66.2
  EXPECT_EQ(DecodeMapImage(grey_scale, p).at(0, 0), 66);
  cv::Mat clear(1, 2, CV_8UC4, cv::Scalar(128, 128, 128, 0));  // fully transparent: unknown
  clear.at<cv::Vec4b>(0, 1)[3] = 200;                           // partly: a value (mean of BGR)
  const OccupancyGrid c = DecodeMapImage(clear, p);
  EXPECT_EQ(c.at(0, 0), OccupancyGrid::kUnknown);
  EXPECT_EQ(c.at(1, 0), 66);
}

TEST(MapIo, ReadsP2P5PngAndRgbFiles) {
  const fs::path d = TempDir("formats");
  const cv::Mat img = ThresholdImage();
  // P2 by hand (ASCII), P5 and PNG by OpenCV, RGB PNG.
  WriteText(d / "a.pgm", "P2\n# ascii\n4 2\n255\n0 89 90 205\n206 254 128 255\n");
  cv::imwrite((d / "b.pgm").string(), img, {cv::IMWRITE_PXM_BINARY, 1});
  cv::imwrite((d / "c.png").string(), img);
  cv::Mat rgb;
  cv::cvtColor(img, rgb, cv::COLOR_GRAY2BGR);
  cv::imwrite((d / "d.png").string(), rgb);
  MapServerParams p;
  p.image = "x";
  const OccupancyGrid want = DecodeMapImage(img, p);
  for (const char* name : {"a.pgm", "b.pgm", "c.png", "d.png"}) {
    WriteText(d / (std::string(name) + ".yaml"), Yaml(name));
    const OccupancyGrid g = LoadMapServerMap((d / (std::string(name) + ".yaml")).string());
    EXPECT_EQ(g.cells, want.cells) << name;
    EXPECT_DOUBLE_EQ(g.resolution_m, 0.1);
    EXPECT_DOUBLE_EQ(g.origin_x, 1.0);
    EXPECT_DOUBLE_EQ(g.origin_y, 2.0);
  }
}

TEST(MapIo, OriginYawRotatesTheGrid) {
  OccupancyGrid g;
  g.resolution_m = 0.5;
  g.origin_x = 10, g.origin_y = 20, g.origin_yaw = M_PI / 2;
  g.width = 4, g.height = 2;
  g.cells.assign(8, OccupancyGrid::kFree);
  // Cell (1, 0) centre in the grid frame (0.75, 0.25) -> world (10 - 0.25, 20 + 0.75).
  const Eigen::Vector2d c = g.CellCentre(1, 0);
  EXPECT_NEAR(c.x(), 9.75, 1e-12);
  EXPECT_NEAR(c.y(), 20.75, 1e-12);
  int cx, cy;
  ASSERT_TRUE(g.CellOf(9.75, 20.75, &cx, &cy));
  EXPECT_EQ(cx, 1);
  EXPECT_EQ(cy, 0);
  EXPECT_FALSE(g.CellOf(10.25, 20.75, &cx, &cy));  // +x of the world is -y of the grid
}

TEST(MapIo, ExportImportRoundTrip) {
  const fs::path d = TempDir("roundtrip");
  OccupancyGrid g;
  g.resolution_m = 0.05;
  g.origin_x = -3.25, g.origin_y = 1.5, g.origin_yaw = 0.3;
  g.width = 7, g.height = 5;
  for (int i = 0; i < 35; ++i) g.cells.push_back(i % 3 == 0 ? OccupancyGrid::kOccupied : i % 3 == 1 ? OccupancyGrid::kFree : OccupancyGrid::kUnknown);
  SaveMapServerMap(g, (d / "m.yaml").string());
  ASSERT_TRUE(fs::exists(d / "m.pgm"));
  const OccupancyGrid h = LoadMapServerMap((d / "m.yaml").string());
  EXPECT_EQ(h.width, 7);
  EXPECT_EQ(h.height, 5);
  EXPECT_EQ(h.cells, g.cells);
  EXPECT_DOUBLE_EQ(h.origin_x, g.origin_x);
  EXPECT_DOUBLE_EQ(h.origin_y, g.origin_y);
  EXPECT_DOUBLE_EQ(h.origin_yaw, g.origin_yaw);
  EXPECT_DOUBLE_EQ(h.resolution_m, g.resolution_m);
  // The PGM is binary P5, as ROS map_saver writes it.
  std::ifstream f(d / "m.pgm", std::ios::binary);
  std::string magic(2, ' ');
  f.read(magic.data(), 2);
  EXPECT_EQ(magic, "P5");
}

TEST(MapIo, ScenarioExportImportsAsTheSameGrid) {
  // semloc map export of a floor-plan scenario, loaded back as a world.map scenario.
  const fs::path d = TempDir("export");
  const fs::path scenario = d / "room.yaml";
  WriteText(scenario, semloc::testing::RoomScenarioYaml());
  harness::MapExportArgs a;
  a.scenario = scenario.string();
  a.output = (d / "maps" / "room_map.yaml").string();
  a.quiet = true;
  ASSERT_EQ(harness::RunMapExport(a), 0);
  const sim::Scenario s = sim::LoadScenario(scenario.string());
  const OccupancyGrid want = RasterizeFloorPlan(s.world, 0.05, s.sensors.laser.height_m);
  const OccupancyGrid got = LoadMapServerMap(a.output);
  EXPECT_EQ(got.width, want.width);
  EXPECT_EQ(got.height, want.height);
  EXPECT_EQ(got.cells, want.cells);
  EXPECT_DOUBLE_EQ(got.origin_x, want.origin_x);
  EXPECT_DOUBLE_EQ(got.origin_y, want.origin_y);
  // As a scenario world: the same grid again, the waypoints inside its free cells.
  std::string text = semloc::testing::RoomScenarioYaml();
  const size_t from = text.find("world:"), to = text.find("trajectory:");
  text.replace(from, to - from, "world:\n  map: maps/room_map.yaml\n");
  WriteText(d / "room_map.yaml", text);
  const sim::Scenario m = sim::LoadScenario((d / "room_map.yaml").string());
  ASSERT_TRUE(m.world.grid);
  EXPECT_EQ(RasterizeFloorPlan(m.world, 0.05, 0.3).cells, want.cells);
}

TEST(MapIo, BadFilesAreClearErrors) {
  const fs::path d = TempDir("errors");
  cv::imwrite((d / "ok.png").string(), ThresholdImage());
  auto error = [&](const std::string& yaml) -> std::string {
    WriteText(d / "m.yaml", yaml);
    try {
      LoadMapServerMap((d / "m.yaml").string());
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error(Yaml("missing.png")).find("cannot read image"), std::string::npos);
  EXPECT_NE(error(Yaml("ok.png")).find("no error"), std::string::npos);
  EXPECT_NE(error("image: ok.png\nresolution: 0.1\n").find("key 'origin': missing"), std::string::npos);
  const std::string bad_res = error("image: ok.png\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\n"
                                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n");
  EXPECT_NE(bad_res.find("m.yaml:2: key 'resolution'"), std::string::npos) << bad_res;
  EXPECT_NE(error(Yaml("ok.png", "mode: raw\n")).find("key 'mode'"), std::string::npos);
  EXPECT_NE(error("image: ok.png\nresolution: 0.1\norigin: [0, 0]\nnegate: 0\noccupied_thresh: 0.65\n"
                  "free_thresh: 0.196\n").find("key 'origin'"), std::string::npos);
  EXPECT_NE(error("image: ok.png\nresolution: 0.1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.5\n"
                  "free_thresh: 0.7\n").find("key 'free_thresh'"), std::string::npos);
  EXPECT_NE(error("image: [ok.png\n").find("m.yaml:"), std::string::npos);
}

// cv::imread chooses its decoder by content, and Debian's OpenCV hands a file with "DICM"
// at byte 128 to GDCM, whose damaged-header assertion aborts the process (the map fuzzer
// found it: tests/fuzz/regressions/map/gdcm-abort). Only PNG, PNM, JPEG and BMP reach
// OpenCV; anything else is a clear error, and a PGM that happens to hold "DICM" at byte
// 128 still reads as a PGM.
TEST(MapIo, OnlyKnownImageFormatsReachTheDecoders) {
  const fs::path d = TempDir("formats");
  std::string dicom(200, '\0');
  dicom.replace(0, 5, "P5\b12");  // not quite a PGM
  dicom.replace(128, 4, "DICM");
  WriteText(d / "dicom.pgm", dicom);
  WriteText(d / "m.yaml", Yaml("dicom.pgm"));
  std::string message = "no error";
  try {
    LoadMapServerMap((d / "m.yaml").string());
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("cannot read image"), std::string::npos) << message;
  EXPECT_NE(message.find("not a PNG, PGM/PPM, JPEG or BMP file"), std::string::npos) << message;
  std::string pgm = "P5 12 10 255\n" + std::string(120, '\xfe');
  pgm.replace(128, 4, "DICM");
  WriteText(d / "real.pgm", pgm);
  WriteText(d / "m.yaml", Yaml("real.pgm"));
  const OccupancyGrid g = LoadMapServerMap((d / "m.yaml").string());
  EXPECT_EQ(g.width, 12);
  EXPECT_EQ(g.height, 10);
}

TEST(MapIo, DecoderMessagesGoIntoTheErrorNotBeforeIt) {
  // OpenCV's log line and libpng's default handler printed to stderr ahead of semloc's
  // own error line; now what they say is part of the error, and stderr stays empty.
  const fs::path d = TempDir("decoder_messages");
  WriteText(d / "short.pgm", "P5\n10 10\n255\nabc");  // 3 of 100 pixel bytes
  std::vector<uchar> png;
  cv::imencode(".png", ThresholdImage(), png);
  std::ofstream(d / "short.png", std::ios::binary).write(reinterpret_cast<const char*>(png.data()), 60);
  for (const std::string image : {"short.pgm", "short.png"}) {
    SCOPED_TRACE(image);
    WriteText(d / "m.yaml", Yaml(image));
    std::string message = "no error";
    ::testing::internal::CaptureStderr();
    try {
      LoadMapServerMap((d / "m.yaml").string());
    } catch (const InputError& e) {
      message = e.what();
    }
    const std::string printed = ::testing::internal::GetCapturedStderr();
    EXPECT_EQ(printed, "");
    EXPECT_NE(message.find("m.yaml:1: key 'image': cannot read image"), std::string::npos) << message;
    EXPECT_NE(message.find(image == "short.pgm" ? "Unexpected end of input stream" : "libpng"), std::string::npos)
        << message;
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

TEST(MapIo, DecoderMessagesAreCapturedSafelyFromSeveralThreads) {
  // Sweep cells load maps on several threads at once: each read swaps file descriptor
  // 2, and two swaps interleaved used to be able to leave stderr in another's file.
  const fs::path d = TempDir("decoder_threads");
  WriteText(d / "short.pgm", "P5\n10 10\n255\nabc");
  WriteText(d / "m.yaml", Yaml("short.pgm"));
  std::atomic<int> right{0};
  ::testing::internal::CaptureStderr();
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&] {
      for (int k = 0; k < 25; ++k) {
        try {
          LoadMapServerMap((d / "m.yaml").string());
        } catch (const InputError& e) {
          right += std::string(e.what()).find("Unexpected end of input stream") != std::string::npos;
        }
      }
    });
  }
  for (std::thread& t : threads) t.join();
  std::fprintf(stderr, "stderr still works\n");
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "stderr still works\n");
  EXPECT_EQ(right.load(), 100);
}

TEST(MapIo, BoundariesAreTheOccupiedCellsEdges) {
  OccupancyGrid g;
  g.resolution_m = 0.1;
  g.width = 5, g.height = 4;
  g.cells.assign(20, OccupancyGrid::kFree);
  g.cells[1 * 5 + 1] = g.cells[1 * 5 + 2] = OccupancyGrid::kOccupied;  // a 2 x 1 block
  const std::vector<Wall> walls = OccupiedBoundaries(g, 2.0);
  ASSERT_EQ(walls.size(), 4u);  // the block's outline, collinear edges merged
  double length = 0;
  for (const Wall& w : walls) length += (w.points[1] - w.points[0]).norm();
  EXPECT_NEAR(length, 0.6, 1e-12);
  // A laser ray from the free space meets the block at its cell edge, not its centre.
  FloorPlan plan;
  plan.walls = walls;
  sim::CollisionWorld world(plan);
  const auto hit = world.CastRay({0.05, 0.15, 0.3}, {0.45, 0.15, 0.3});
  ASSERT_TRUE(hit.hit);
  EXPECT_NEAR(hit.point.x(), 0.1, 1e-6);
}

TEST(MapIo, ScenariosOnTheMitMapsLoadAsWorlds) {
  // Load time is a benchmark figure (BM_LoadMapWorld, docs/performance.md), not asserted here.
  for (const char* name : {"mit_building31.yaml", "mit_stata_basement.yaml"}) {
    const sim::Scenario s = sim::LoadScenario(std::string(SEMLOC_SOURCE_DIR) + "/scenarios/" + name);
    sim::CollisionWorld world(s.world);
    ASSERT_TRUE(s.world.grid) << name;
    EXPECT_FALSE(s.world.walls.empty());
    // The simulated laser agrees with the grid: every return ends in an occupied cell.
    sim::LaserModel laser(s.sensors.laser, 1);
    const auto& w0 = s.trajectory.waypoints.front().position;
    const LaserScan scan = laser.Scan(world, {w0.x(), w0.y(), 0.0}, 0.0);
    int returns = 0, on_wall = 0;
    for (size_t i = 0; i < scan.ranges.size(); ++i) {
      const double r = scan.ranges[i];
      if (!(r < s.sensors.laser.range_max_m)) continue;
      const double a = scan.angle_min + i * scan.angle_increment;
      // A point 2 cm beyond the hit lies in an occupied cell.
      int cx, cy;
      ++returns;
      if (s.world.grid->CellOf(w0.x() + (r + 0.02) * std::cos(a), w0.y() + (r + 0.02) * std::sin(a), &cx, &cy) &&
          s.world.grid->at(cx, cy) == OccupancyGrid::kOccupied)
        ++on_wall;
    }
    EXPECT_GT(returns, 100) << name;
    EXPECT_GE(on_wall, 0.9 * returns) << name;
  }
}

TEST(MapIo, ScenarioMapErrorsNameTheKey) {
  const std::string text = "name: m\nduration: 5\nworld: {map: nowhere.yaml}\ntrajectory: {waypoints: [[0, 0]]}\n"
                           "sensors: {laser: {}}\n";
  try {
    sim::ParseScenario(text, "/tmp/x.yaml");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("world.map"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nowhere.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace semloc
