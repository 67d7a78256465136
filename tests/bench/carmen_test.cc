#include "core/carmen_log.h"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <algorithm>
#include <fstream>
#include <utility>
#include <vector>

#include "bench/harness/commands.h"
#include "bench/harness/maps.h"
#include "core/dataset.h"
#include "core/error.h"
#include "localization/laser/grid_mapping.h"
#include "core/map_io.h"
#include "sim/world/scenario.h"
#include "test_util.h"

namespace semloc {
namespace {

namespace fs = std::filesystem;

fs::path Temp(const std::string& name) { return semloc::testing::FreshTempDir("semloc_carmen_" + name); }

std::string Write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
  return p.string();
}

// Three beams; the second is a no-return (at the 80.99 m maximum).
const char* kLog =
    "# CARMEN log\n"
    "PARAM robot_front_laser_max 80.99 1.0 host 1.0\n"
    "ODOM 0 0 0 0 0 0 0.5 host 0.5\n"
    "FLASER 3 1.5 80.99 2.25 1.0 2.0 0.5 1.0 2.0 0.5 1.0 host 1.0\n"
    "NEFF 10\n"
    "ODOM 0.1 0 0 0.2 0 0 0 host 0\n"
    "FLASER 3 1.5 3.0 2.25 1.1 2.0 0.5 1.1 2.0 0.5 1.0 host 1.0\n"
    "FLASER 3 1.5 3.0 2.25 1.2 2.0 0.6 1.2 2.0 0.6 1.5 host 1.5\n"
    "RLASER 1 2 3\n";

TEST(Carmen, ParsesEveryLineTypeAndAppliesThePolicies) {
  const fs::path d = Temp("parse");
  const CarmenLog log = ReadCarmenLog(Write(d / "a.log", kLog));
  EXPECT_EQ(log.comments, 1);
  EXPECT_EQ(log.params.at("robot_front_laser_max"), "80.99");
  // Every scan is kept; the second repeats t = 1.0 in both timestamps, so the times are
  // synthesised at the default 1 Hz from the order.
  ASSERT_EQ(log.scans.size(), 3u);
  EXPECT_TRUE(log.time_synthesised);
  EXPECT_EQ(log.times_not_increasing, 1);
  EXPECT_NE(log.time_rule.find("SYNTHESISED at 1 Hz"), std::string::npos) << log.time_rule;
  EXPECT_EQ(log.skipped.count("FLASER: timestamp not increasing"), 0u);
  EXPECT_EQ(log.skipped.at("NEFF lines"), 1);
  EXPECT_EQ(log.skipped.at("RLASER lines"), 1);
  EXPECT_EQ(log.skipped.at("ODOM: timestamp not increasing"), 1);  // t = 0 after t = 0.5
  ASSERT_EQ(log.odom.size(), 1u);
  EXPECT_EQ(log.beams, 3);
  EXPECT_DOUBLE_EQ(log.range_max, 80.99);  // from PARAM
  // Three beams, no geometry in the log: 180 deg from -90, n odd: 180 / (n - 1).
  EXPECT_NEAR(log.angle_min, -M_PI / 2, 1e-12);
  EXPECT_NEAR(log.angle_increment, 90 * M_PI / 180, 1e-12);
  EXPECT_NE(log.geometry_rule.find("convention"), std::string::npos) << log.geometry_rule;
  const CarmenScan& s = log.scans[0];
  EXPECT_EQ(s.line, 4);
  EXPECT_FLOAT_EQ(s.ranges[0], 1.5f);
  EXPECT_FLOAT_EQ(s.ranges[2], 2.25f);
  EXPECT_DOUBLE_EQ(s.x, 1.0);
  EXPECT_DOUBLE_EQ(s.theta, 0.5);
  EXPECT_DOUBLE_EQ(s.ipc_t, 1.0);
  EXPECT_DOUBLE_EQ(log.scans[2].ipc_t, 1.5);
  EXPECT_DOUBLE_EQ(s.t, 0.0);
  EXPECT_DOUBLE_EQ(log.scans[2].t, 2.0);
  EXPECT_FALSE(log.has_raw_odometry);  // pose fields == odometry fields
  CarmenOptions o;
  o.range_max_m = 50;
  o.angle_min_deg = -45;
  o.angle_increment_deg = 1;
  o.rate_hz = 4;
  const CarmenLog l2 = ReadCarmenLog((d / "a.log").string(), o);
  EXPECT_DOUBLE_EQ(l2.range_max, 50);
  EXPECT_NEAR(l2.angle_min, -M_PI / 4, 1e-12);
  EXPECT_NEAR(l2.angle_increment, M_PI / 180, 1e-12);
  EXPECT_NE(l2.geometry_rule.find("--angle-increment"), std::string::npos);
  EXPECT_DOUBLE_EQ(l2.scans[2].t, 0.5);  // 4 Hz
}

// n beams of range r in a FLASER line at pose (x, 0, 0), timestamps ipc and logger.
std::string Flaser(int n, double x, const std::string& ipc, const std::string& logger) {
  std::string line = "FLASER " + std::to_string(n);
  for (int i = 0; i < n; ++i) line += " 2.0";
  const std::string p = std::to_string(x) + " 0 0 ";
  return line + " " + p + p + ipc + " host " + logger + "\n";
}

TEST(Carmen, TheBeamGeometryComesFromTheLogAndSaysWhichRuleDecided) {
  const fs::path d = Temp("geometry");
  auto read = [&](const std::string& text) { return ReadCarmenLog(Write(d / "g.log", text)); };
  // The convention: 180 deg over n beams, both ends included for odd n.
  for (const auto& [n, inc] : std::vector<std::pair<int, double>>{{180, 1.0}, {181, 1.0}, {360, 0.5}, {361, 0.5}}) {
    const CarmenLog log = read(Flaser(n, 0, "1", "1"));
    EXPECT_NEAR(log.angle_increment * 180 / M_PI, inc, 1e-12) << n;
    EXPECT_NEAR(log.angle_min, -M_PI / 2, 1e-12) << n;
  }
  // PARAM fov (radians, as CSAIL's log writes it) and resolution (degrees).
  const std::string param = "PARAM laser_front_laser_fov 3.14159 1 h 1\nPARAM laser_front_laser_resolution 0.5 1 h 1\n";
  const CarmenLog p = read(param + Flaser(361, 0, "1", "1"));
  EXPECT_NEAR(p.angle_increment * 180 / M_PI, 0.5, 1e-12);
  EXPECT_NEAR(p.angle_min * 180 / M_PI, -90, 1e-3);
  EXPECT_NE(p.geometry_rule.find("PARAM laser_front_laser_fov"), std::string::npos) << p.geometry_rule;
  // A PARAM geometry that does not fit the beam count falls back to the convention, and says so.
  const CarmenLog misfit = read(param + Flaser(180, 0, "1", "1"));
  EXPECT_NEAR(misfit.angle_increment * 180 / M_PI, 1.0, 1e-12);
  EXPECT_NE(misfit.geometry_rule.find("do not fit n"), std::string::npos) << misfit.geometry_rule;
  // ROBOTLASER1 carries the angles (radians): a 100 deg fan of 101 beams from -50 deg.
  const std::string robot = "ROBOTLASER1 0 -0.872664626 1.745329252 0.01745329252 30 0.01 0 101\n";
  const CarmenLog r = read(robot + param + Flaser(101, 0, "1", "1"));
  EXPECT_NEAR(r.angle_min * 180 / M_PI, -50, 1e-6);
  EXPECT_NEAR(r.angle_increment * 180 / M_PI, 1, 1e-6);
  EXPECT_NE(r.geometry_rule.find("ROBOTLASER1 (line 1)"), std::string::npos) << r.geometry_rule;
}

TEST(Carmen, TimestampsThatDoNotIncreaseAreReplacedAndCounted) {
  const fs::path d = Temp("times");
  auto read = [&](const std::string& text) { return ReadCarmenLog(Write(d / "t.log", text)); };
  // Increasing ipc_timestamps are the times.
  const CarmenLog ok = read(Flaser(1, 0, "5.0", "9") + Flaser(1, 1, "5.5", "9"));
  EXPECT_EQ(ok.time_rule, "ipc_timestamp");
  EXPECT_DOUBLE_EQ(ok.scans[1].t, 5.5);
  // Quantised ipc_timestamps (printed with 6 digits), increasing logger_timestamps.
  const CarmenLog logger = read(Flaser(1, 0, "1.13486e+09", "1134860000.25") + Flaser(1, 1, "1.13486e+09", "1134860000.75"));
  EXPECT_EQ(logger.scans.size(), 2u);
  EXPECT_NE(logger.time_rule.find("logger_timestamp (1 of 2 scans"), std::string::npos) << logger.time_rule;
  EXPECT_DOUBLE_EQ(logger.scans[1].t, 1134860000.75);
  // Every timestamp 0 (the Orebro log), or NaN: synthesised, nothing dropped.
  const CarmenLog zero = read(Flaser(1, 0, "0", "0") + Flaser(1, 1, "0", "0") + Flaser(1, 2, "nan", "nan"));
  ASSERT_EQ(zero.scans.size(), 3u);
  EXPECT_TRUE(zero.time_synthesised);
  EXPECT_EQ(zero.times_not_increasing, 2);
  EXPECT_DOUBLE_EQ(zero.scans[2].t, 2.0);
  // A subnormal ODOM timestamp is a number (Orebro: 5.45506e-312).
  EXPECT_NO_THROW(read(Flaser(1, 0, "1", "1") + "ODOM 0 0 0 0 0 0 5.45506e-312 h 5.45506e-312\n"));
  // An overflowing one is not, nor a pose that is not finite.
  try {
    read(Flaser(1, 0, "1", "1") + "ODOM 0 0 0 0 0 0 1e999 h 1\n");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.log:2: ODOM: field 7 '1e999' is not a number"), std::string::npos) << e.what();
  }
  try {
    read("FLASER 1 2.0 nan 0 0 0 0 0 1 h 1\n");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.log:1: FLASER: a pose field is not finite"), std::string::npos) << e.what();
  }
}

// Every shipped log imports all of its scans, with the geometry and time rule its
// quirks call for, and its scans agree with each other best (within 5 %) at the decided
// geometry; every other increment is far worse -- for ACES the 0.5 deg an import
// assumed before, where its 180 beams cover 90 deg.
TEST(Carmen, EveryShippedLogImportsAndItsDecidedGeometryGivesTheSharpestMap) {
  struct Expect {
    const char* file;
    size_t scans;
    int beams;
    double increment_deg;
    const char* rule;
    const char* time;
  };
  const Expect logs[] = {
      {"aces-corrected.log.gz", 440, 180, 1.0, "convention", "ipc_timestamp"},
      {"csail-corrected.log.gz", 406, 361, 0.5, "PARAM laser_front_laser_fov", "SYNTHESISED"},
      {"orebro-corrected.log.gz", 237, 181, 1.0, "convention", "SYNTHESISED"},
      {"seattle-corrected.log.gz", 241, 361, 0.5, "convention", "ipc_timestamp"},
  };
  for (const Expect& e : logs) {
    SCOPED_TRACE(e.file);
    const CarmenLog log = ReadCarmenLog(std::string(SEMLOC_SOURCE_DIR) + "/data/laser/" + e.file);
    EXPECT_EQ(log.scans.size(), e.scans);
    EXPECT_EQ(log.beams, e.beams);
    EXPECT_NEAR(log.angle_increment * 180 / M_PI, e.increment_deg, 1e-9);
    EXPECT_NE(log.geometry_rule.find(e.rule), std::string::npos) << log.geometry_rule;
    EXPECT_EQ(log.time_rule.rfind(e.time, 0), 0u) << log.time_rule;
    const std::vector<harness::GeometryScore> scores = harness::ScoreCarmenGeometries(log);
    const auto best = std::min_element(scores.begin(), scores.end(), [](const auto& a, const auto& b) {
      return a.held_out_m < b.held_out_m;
    });
    const auto decided = std::find_if(scores.begin(), scores.end(), [&](const auto& g) {
      return std::abs(g.angle_increment - log.angle_increment) < 1e-9 && std::abs(g.angle_min - log.angle_min) < 1e-6;
    });
    ASSERT_NE(decided, scores.end());
    EXPECT_LE(decided->held_out_m, 1.05 * best->held_out_m);
    EXPECT_LT(decided->held_out_m, 0.07);  // m: the scans draw the same walls
    for (const harness::GeometryScore& g : scores) {
      if (std::abs(g.angle_increment - log.angle_increment) * 180 / M_PI > 0.1) {
        EXPECT_GT(g.held_out_m, 3 * decided->held_out_m) << g.angle_increment * 180 / M_PI << " deg";
      }
    }
  }
}

TEST(Carmen, MalformedLinesNameTheirLine) {
  const fs::path d = Temp("bad");
  auto error = [&](const std::string& text) -> std::string {
    try {
      ReadCarmenLog(Write(d / "b.log", text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(error("# x\nFLASER 3 1 2 3 0 0 0 0 0 0 1 host\n").find("b.log:2: FLASER: expected 14 fields"),
            std::string::npos);
  EXPECT_NE(error("FLASER 2 1 x 0 0 0 0 0 0 1 host 1\n").find("b.log:1: FLASER: field 3 'x' is not a number"),
            std::string::npos);
  EXPECT_NE(error("FLASER 1 1 0 0 0 0 0 0 1 host 1\nFLASER 2 1 1 0 0 0 0 0 0 2 host 2\n").find("b.log:2"),
            std::string::npos);
  EXPECT_NE(error("FLASER 1 1 0 0 0 0 0 0 1 host 1\nODOM 1 2 3\n").find("b.log:2: ODOM: expected 10 fields"),
            std::string::npos);
  EXPECT_NE(error("PARAM lonely\n").find("b.log:1: PARAM"), std::string::npos);
  EXPECT_NE(error("FLASER -3 1\n").find("b.log:1: FLASER: bad number"), std::string::npos);
  EXPECT_NE(error("# nothing\n").find("no FLASER scans"), std::string::npos);
  EXPECT_NE(error("").find("no FLASER"), std::string::npos);
  try {
    ReadCarmenLog((d / "missing.log").string());
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cannot open"), std::string::npos);
  }
}

TEST(Carmen, ReadsGzipAndRawOdometry) {
  const fs::path d = Temp("gz");
  const std::string text = "FLASER 1 2.0 0 0 0 0.1 0 0 1.0 h 1.0\nFLASER 1 2.0 0.5 0 0 0.6 0 0 2.0 h 2.0\n";
  gzFile f = gzopen((d / "c.log.gz").c_str(), "wb");
  gzwrite(f, text.data(), static_cast<unsigned>(text.size()));
  gzclose(f);
  const CarmenLog log = ReadCarmenLog((d / "c.log.gz").string());
  ASSERT_EQ(log.scans.size(), 2u);
  EXPECT_TRUE(log.has_raw_odometry);
  EXPECT_DOUBLE_EQ(log.scans[1].odom_x, 0.6);
  EXPECT_DOUBLE_EQ(log.range_max, 80);  // no PARAM: the default
}

TEST(Carmen, FreiburgLogImportsWithItsScanCountAndRanges) {
  const std::string log_path = std::string(SEMLOC_SOURCE_DIR) + "/data/laser/freiburg-079-corrected.log.gz";
  const CarmenLog log = ReadCarmenLog(log_path);
  EXPECT_EQ(log.scans.size(), 4791u);
  EXPECT_EQ(log.beams, 360);
  EXPECT_EQ(log.skipped.at("NEFF lines"), 4791);
  EXPECT_DOUBLE_EQ(log.range_max, 80.99);
  EXPECT_FALSE(log.has_raw_odometry);
  double max_valid = 0, min_valid = INFINITY, t0 = log.scans.front().t, t1 = log.scans.back().t;
  long no_return = 0, returns = 0;
  for (const CarmenScan& s : log.scans)
    for (float r : s.ranges) {
      if (r >= log.range_max) {
        ++no_return;
        EXPECT_GT(r, 81.7f);  // stored as ~81.8-81.9 m
      } else {
        ++returns;
        max_valid = std::max<double>(max_valid, r), min_valid = std::min<double>(min_valid, r);
      }
    }
  EXPECT_LE(max_valid, 36.7);
  EXPECT_GT(max_valid, 36.0);
  EXPECT_GT(min_valid, 0);
  EXPECT_GT(no_return, 0);
  EXPECT_EQ(returns + no_return, 4791L * 360);
  EXPECT_NEAR(t0, 0.23, 0.01);
  EXPECT_NEAR(t1, 1061.5, 0.1);

  // Options out of their domain are command-line errors naming the option; nothing is written.
  {
    harness::ImportCarmenArgs bad;
    bad.log = log_path;
    bad.output = (Temp("freiburg_bad") / "ds").string();
    bad.rate_hz = 0;
    try {
      harness::RunImportCarmen(bad);
      FAIL() << "--rate 0 must be refused";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("<command line>: --rate: Violated constraint: carmen.rate_hz > 0"),
                std::string::npos) << e.what();
    }
    bad.rate_hz = 1, bad.range_max_m = NAN;
    EXPECT_THROW(harness::RunImportCarmen(bad), InputError);
    EXPECT_FALSE(fs::exists(bad.output));
  }

  // The import writes a dataset that replays: one laser frame per scan, odometry simulated.
  const fs::path d = Temp("freiburg");
  harness::ImportCarmenArgs a;
  a.log = log_path;
  a.output = (d / "ds").string();
  a.quiet = true;
  ASSERT_EQ(harness::RunImportCarmen(a), 0);
  DatasetReader reader(a.output);
  EXPECT_EQ(reader.size(), 4791u);
  ASSERT_TRUE(reader.meta().laser);
  EXPECT_EQ(reader.meta().laser->beams, 360);
  EXPECT_EQ(ReadGroundTruth(a.output).size(), 4791u);
  SensorFrame f;
  ASSERT_TRUE(reader.Next(&f));
  ASSERT_TRUE(f.scan);
  EXPECT_EQ(f.odom.size(), 1u);
}

TEST(GridMapping, MapOfASimulatedRoomMatchesItsFloorPlan) {
  // Known poses and simulated scans in the room: the built map's occupied cells lie on
  // the rasterised walls and its free cells inside.
  const fs::path d = Temp("mapbuild");
  const std::string scenario = Write(d / "room.yaml", semloc::testing::RoomScenarioYaml());
  harness::SimArgs sim;
  sim.scenario = scenario;
  sim.output_dir = (d / "ds").string();
  sim.quiet = true;
  ASSERT_EQ(harness::RunSimCommand(sim), 0);
  harness::MapBuildArgs b;
  b.dataset = sim.output_dir;
  b.output = (d / "built.yaml").string();
  b.quiet = true;
  ASSERT_EQ(harness::RunMapBuild(b), 0);
  const OccupancyGrid built = LoadMapServerMap(b.output);
  const sim::Scenario s = sim::LoadScenario(scenario);
  const OccupancyGrid truth = RasterizeFloorPlan(s.world, 0.05, s.sensors.laser.height_m);
  long occupied = 0, near_truth = 0, free_cells = 0, free_wrong = 0;
  for (int cy = 0; cy < built.height; ++cy)
    for (int cx = 0; cx < built.width; ++cx) {
      const Eigen::Vector2d c = built.CellCentre(cx, cy);
      const int8_t v = built.at(cx, cy);
      if (v == OccupancyGrid::kUnknown) continue;
      // Is there a truly occupied cell within 0.1 m?
      bool near = false;
      for (double dx = -0.1; dx <= 0.1 + 1e-9; dx += 0.05)
        for (double dy = -0.1; dy <= 0.1 + 1e-9; dy += 0.05) {
          int tx, ty;
          if (truth.CellOf(c.x() + dx, c.y() + dy, &tx, &ty) && truth.at(tx, ty) == OccupancyGrid::kOccupied) near = true;
        }
      if (v == OccupancyGrid::kOccupied) ++occupied, near_truth += near;
      if (v == OccupancyGrid::kFree) {
        ++free_cells;
        int tx, ty;
        free_wrong += !truth.CellOf(c.x(), c.y(), &tx, &ty) || truth.at(tx, ty) == OccupancyGrid::kUnknown;
      }
    }
  EXPECT_GT(occupied, 500);  // 36 m of walls at 0.05 m, and the cut objects
  EXPECT_GE(near_truth, 0.97 * occupied);
  EXPECT_GT(free_cells, 0.6 * 10 * 8 / (0.05 * 0.05));
  EXPECT_LE(free_wrong, 0.01 * free_cells);
}

TEST(LaserPipeline, LocalizesOnARealMapAndIsDeterministic) {
  // The laser pipeline (semloc run on a laser-only scenario) in the Stata basement map.
  const fs::path d = Temp("laserpipe");
  harness::RunArgs r;
  r.scenario = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/mit_stata_basement.yaml";
  r.overrides = {"duration=100"};
  r.quiet = true;
  r.output_dir = (d / "a").string();
  ASSERT_EQ(harness::RunPipelineCommand(r), 0);
  r.output_dir = (d / "b").string();
  ASSERT_EQ(harness::RunPipelineCommand(r), 0);
  auto read = [](const fs::path& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), {});
  };
  const std::string a = read(d / "a" / "estimate.tum");
  EXPECT_FALSE(a.empty());
  EXPECT_EQ(a, read(d / "b" / "estimate.tum"));
  const std::string m = read(d / "a" / "metrics.json");
  EXPECT_NE(m.find("\"method\": \"laser\""), std::string::npos);
}

}  // namespace
}  // namespace semloc
