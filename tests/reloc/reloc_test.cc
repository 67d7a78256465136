#include "localization/reloc/relocation_net.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include "bench/harness/commands.h"
#include "bench/harness/options.h"
#include "bench/harness/reloc.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/rng.h"
#include "localization/localizer.h"
#include "sim/simulator.h"
#include "test_util.h"

namespace semloc {
namespace {
namespace fs = std::filesystem;

// A scan of a straight wall `d` metres ahead (beams over +-60 degrees hit it).
LaserScan WallAhead(double d) {
  LaserScan s;
  s.angle_min = -kPi / 3;
  s.angle_increment = (2 * kPi / 3) / 120;
  s.range_min = 0.1;
  s.range_max = 30;
  for (int k = 0; k <= 120; ++k) s.ranges.push_back(static_cast<float>(d / std::cos(s.angle_min + k * s.angle_increment)));
  return s;
}

TEST(LaserImage, ChannelsShowTheScanInTheRobotFrame) {
  const LaserScan scan = WallAhead(2.0);
  LaserImageOptions o;
  o.channels = 6;
  o.size_px = 64;
  o.m_per_px = 0.25;
  const std::vector<float> img = LaserImage({&scan}, o);
  ASSERT_EQ(img.size(), 6u * 64 * 64);
  auto at = [&](int c, int row, int col) { return img[(static_cast<size_t>(c) * 64 + row) * 64 + col]; };
  // Forward is up: the wall 2 m ahead is 8 pixels above the centre row 32, i.e. row 24.
  EXPECT_GT(at(0, 24, 32), 0.0f);  // hits
  EXPECT_NEAR(at(1, 24, 32), 2.0 / 30, 1e-3);  // range / range_max
  EXPECT_NEAR(at(2, 24, 32), 0.5, 0.05);       // the middle beam
  EXPECT_EQ(at(4, 24, 32), 1.0f);              // occupied
  EXPECT_EQ(at(3, 28, 32), 1.0f);              // free between robot and wall
  EXPECT_EQ(at(5, 40, 32), 1.0f);              // behind the robot: unknown
  EXPECT_EQ(at(0, 40, 32), 0.0f);
  // Each cell is exactly one of free / occupied / unknown.
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 64; ++c) EXPECT_EQ(at(3, r, c) + at(4, r, c) + at(5, r, c), 1.0f);
  // Stacks: 18 channels are the three scans' six, oldest first; 3 are the RGB of one.
  const LaserScan near = WallAhead(1.0);
  o.channels = 18;
  const std::vector<float> stack = LaserImage({&scan, &scan, &near}, o);
  EXPECT_EQ(stack[(static_cast<size_t>(0) * 64 + 24) * 64 + 32], at(0, 24, 32));
  EXPECT_GT(stack[(static_cast<size_t>(12) * 64 + 28) * 64 + 32], 0.0f);  // newest: wall at 1 m, row 28
  o.channels = 3;
  EXPECT_EQ(LaserImage({&scan}, o).size(), 3u * 64 * 64);
  o.channels = 12;
  EXPECT_THROW(LaserImage({&scan}, o), std::invalid_argument);  // needs two scans
}

TEST(LaserImage, CanonicalFrameUndoesTheHeadingModuloNinetyDegrees) {
  // The same wall 2 m ahead seen with the robot turned by 0.3 rad: the wall runs at
  // 90 deg - 0.3 rad in the robot frame, so the dominant direction is -0.3 (mod 90 deg).
  LaserScan turned = WallAhead(2.0);
  for (size_t k = 0; k < turned.ranges.size(); ++k) {
    const double a = turned.angle_min + k * turned.angle_increment;
    turned.ranges[k] = std::cos(a + 0.3) > 0.2 ? static_cast<float>(2.0 / std::cos(a + 0.3)) : 30.0f;
  }
  EXPECT_NEAR(CanonicalRotation(turned), -0.3, 0.01);
  EXPECT_NEAR(CanonicalRotation(WallAhead(2.0)), 0.0, 0.01);
  LaserImageOptions o{6, 64, 0.25, true};
  double rotation = 0;
  const std::vector<float> img = LaserImage({&turned}, o, &rotation);
  EXPECT_NEAR(rotation, -0.3, 0.01);
  // Turned back, the wall lies across the image again: occupied at row 24 (2 m ahead).
  auto at = [&](int c, int row, int col) { return img[(static_cast<size_t>(c) * 64 + row) * 64 + col]; };
  for (int col : {26, 32, 38}) EXPECT_EQ(at(4, 24, col), 1.0f) << col;
}

class RelocNetTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("semloc_reloc_test_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A learnable toy: the wall distance ahead encodes x.
  static std::vector<RelocSample> Samples(int n, uint64_t seed, const LaserImageOptions& o) {
    Rng rng(seed);
    std::vector<RelocSample> out;
    for (int i = 0; i < n; ++i) {
      const double x = rng.Uniform(0.5, 3.5);
      const LaserScan s = WallAhead(x);
      out.push_back({LaserImage({&s}, o), static_cast<float>(x), 1.0f, 0.0f, 0.0f, 0});
    }
    return out;
  }
  fs::path dir_;
};

TEST_F(RelocNetTest, KModeHeadNamesBothPlacesOfAnAmbiguousScan) {
  // Every scan shows a wall 1-3 m ahead whatever the place, and the robot is at x = 1 or
  // x = 3 with equal chance (two look-alike places). The least-squares regressor answers
  // the mean, x = 2, where the robot never is; the K-mode head puts a mode at each place.
  const LaserImageOptions o{6, 16, 0.5};
  auto samples = [&](int n, uint64_t seed) {
    Rng rng(seed);
    std::vector<RelocSample> out;
    for (int i = 0; i < n; ++i) {
      const LaserScan s = WallAhead(rng.Uniform(1.0, 3.0));
      out.push_back({LaserImage({&s}, o), rng.Uniform() < 0.5 ? 1.0f : 3.0f, 1.0f, 0.0f, 0.0f, 0});
    }
    return out;
  };
  RelocTrainOptions t;
  t.epochs = 12;
  t.batch_size = 16;
  t.learning_rate = 3e-3;
  t.threads = 1;
  const LaserScan probe = WallAhead(2.0);
  const std::vector<float> image = LaserImage({&probe}, o);

  RelocationNet regressor(o, {{"toy", 0, 4, 0, 4}}, 3, 1);
  regressor.Train(samples(128, 1), {}, t);
  const RelocPrediction r = regressor.Predict(image);
  ASSERT_EQ(r.modes.size(), 1u);
  EXPECT_NEAR(r.x, 2.0, 0.35);

  RelocationNet multi(o, {{"toy", 0, 4, 0, 4}}, 3, 4);
  t.epochs = 30;
  const auto history = multi.Train(samples(128, 1), samples(32, 2), t);
  EXPECT_LT(history.back().train_loss, history.front().train_loss);
  const RelocPrediction m = multi.Predict(image);
  ASSERT_EQ(m.modes.size(), 4u);
  double total = 0;
  for (size_t k = 0; k < m.modes.size(); ++k) {
    total += m.modes[k].weight;
    if (k > 0) {
      EXPECT_GE(m.modes[k - 1].weight, m.modes[k].weight);  // strongest first
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-5);
  EXPECT_EQ(m.x, m.modes[0].x);
  // The weight of the modes near each place (within 0.5 m; the regressor's answer is
  // 1 m from both).
  double near1 = 0, near3 = 0;
  for (const PoseHypothesis& h : m.modes) {
    if (std::hypot(h.x - 1.0, h.y - 1.0) < 0.5) near1 += h.weight;
    if (std::hypot(h.x - 3.0, h.y - 1.0) < 0.5) near3 += h.weight;
  }
  EXPECT_GT(near1, 0.3) << near1 << " " << near3;
  EXPECT_GT(near3, 0.3) << near1 << " " << near3;
  // Seeding keeps both places: the modes of weight >= 0.2, renormalised.
  const std::vector<PoseHypothesis> seeds = SeedingModes(m, 0.2);
  ASSERT_GE(seeds.size(), 2u);
  total = 0;
  for (const PoseHypothesis& h : seeds) total += h.weight;
  EXPECT_NEAR(total, 1.0, 1e-9);

  // Saved and loaded, a K-mode model predicts the same modes.
  const std::string path = (dir_ / "modes.pt").string();
  multi.Save(path);
  const RelocationNet loaded = RelocationNet::Load(path);
  EXPECT_EQ(loaded.modes(), 4);
  const RelocPrediction l = loaded.Predict(image);
  ASSERT_EQ(l.modes.size(), m.modes.size());
  for (size_t k = 0; k < m.modes.size(); ++k) {
    EXPECT_EQ(l.modes[k].x, m.modes[k].x);
    EXPECT_EQ(l.modes[k].weight, m.modes[k].weight);
  }
  EXPECT_THROW(RelocationNet(o, {{"toy", 0, 4, 0, 4}}, 3, 0), InputError);
}

// libtorch is a module (localization/reloc/torch_module.h): a command that makes or reads
// no network runs without it, one that does names it when it cannot be loaded, and the
// module found beside the program is the one every command here loads.
TEST(TorchModule, OnlyCommandsThatUseTheNetworkLoadIt) {
  using testing::FreshTempDir, testing::Semloc, testing::Slurp;
  const fs::path dir = FreshTempDir("semloc_torch_module");
  const std::string missing = "SEMLOC_TORCH_MODULE=" + (dir / "none.so").string() + " ";
  const std::string laser = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/freiburg_079.yaml --set duration=3 -q ";
  const int status = std::system(("env " + missing + SEMLOC_BINARY + " run " + laser + "-o " + (dir / "run2").string() +
                                  " > " + (dir / "log.txt").string() + " 2>&1").c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << Slurp(dir / "log.txt");
  const std::string train = " reloc train " + laser + "--samples 16 --epochs 1 --size 16 --m-per-px 1 -o ";
  const int failed = std::system(("env " + missing + SEMLOC_BINARY + train + (dir / "m.pt").string() + " > " +
                                  (dir / "log.txt").string() + " 2>&1").c_str());
  EXPECT_TRUE(WIFEXITED(failed) && WEXITSTATUS(failed) == 1);
  const std::string log = Slurp(dir / "log.txt");
  EXPECT_NE(log.find("cannot load semloc's libtorch module"), std::string::npos) << log;
  EXPECT_NE(log.find((dir / "none.so").string()), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(dir / "m.pt"));
  std::string out;
  EXPECT_EQ(Semloc(train + (dir / "m.pt").string(), dir, &out), 0) << out;
  EXPECT_TRUE(fs::exists(dir / "m.pt"));
  fs::remove_all(dir);
}

TEST(SeedingModes, KeepsTheStrongestAndTheModesAboveTheWeight) {
  RelocPrediction p;
  p.modes = {{1, 1, 0, 0.6}, {2, 2, 0, 0.3}, {3, 3, 0, 0.1}};
  const std::vector<PoseHypothesis> two = SeedingModes(p, 0.2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_DOUBLE_EQ(two[0].weight, 0.6 / 0.9);
  EXPECT_DOUBLE_EQ(two[1].x, 2);
  const std::vector<PoseHypothesis> one = SeedingModes(p, 0.9);  // the strongest always
  ASSERT_EQ(one.size(), 1u);
  EXPECT_DOUBLE_EQ(one[0].weight, 1.0);
  EXPECT_EQ(SeedingModes(p, 0.0).size(), 3u);
}

TEST(FusedScene, WeighsEveryQuerysClassProbabilities) {
  const auto query = [](std::vector<double> probabilities) {
    RelocPrediction p;
    p.scene = static_cast<int>(std::max_element(probabilities.begin(), probabilities.end()) - probabilities.begin());
    p.scene_probabilities = std::move(probabilities);
    return p;
  };
  // One unsure query for scene 1 against two confident ones for scene 0.
  EXPECT_EQ(FusedScene({query({0.45, 0.55}), query({0.9, 0.1}), query({0.8, 0.2})}), 0);
  // One confident query outweighs two unsure ones: 0.02 * 0.6 * 0.6 < 0.98 * 0.4 * 0.4.
  EXPECT_EQ(FusedScene({query({0.02, 0.98}), query({0.6, 0.4}), query({0.6, 0.4})}), 1);
  EXPECT_EQ(FusedScene({query({0.3, 0.7})}), 1);
  // Scene 0 has the largest product (0.16, against 0.072 and 0.066), but no query classified
  // it, so none has modes there: the choice is among scenes 1 and 2.
  EXPECT_EQ(FusedScene({query({0.4, 0.45, 0.15}), query({0.4, 0.16, 0.44})}), 1);
  EXPECT_THROW(FusedScene({}), std::out_of_range);
}

TEST_F(RelocNetTest, RefreshReplacesSamplesBetweenEpochs) {
  const LaserImageOptions o{6, 16, 0.5};
  RelocationNet net(o, {{"toy", 0, 4, 0, 4}}, 3);
  RelocTrainOptions t;
  t.epochs = 3;
  t.batch_size = 16;
  t.threads = 1;
  std::vector<int> epochs;
  net.Train(Samples(32, 1, o), {}, t, {}, [&](int epoch, std::vector<RelocSample>* set) {
    epochs.push_back(epoch);
    *set = Samples(32, 10 + epoch, o);  // a new set of the same size
  });
  EXPECT_EQ(epochs, (std::vector<int>{1, 2}));  // after every epoch but the last
  EXPECT_THROW(net.Train(Samples(32, 1, o), {}, t, {}, [&](int, std::vector<RelocSample>* set) { set->pop_back(); }),
               std::invalid_argument);
}

TEST_F(RelocNetTest, LossFallsAndASavedModelPredictsIdentically) {
  const LaserImageOptions o{6, 32, 0.25};
  RelocationNet net(o, {{"toy", 0, 4, 0, 4}}, 3);
  RelocTrainOptions t;
  t.epochs = 6;
  t.batch_size = 16;
  t.threads = 1;
  const auto history = net.Train(Samples(160, 1, o), Samples(40, 2, o), t);
  ASSERT_EQ(history.size(), 6u);
  EXPECT_LT(history.back().train_loss, 0.5 * history.front().train_loss)
      << history.front().train_loss << " -> " << history.back().train_loss;
  EXPECT_LT(history.back().validation_position_error_m, history.front().validation_position_error_m);

  const std::string path = (dir_ / "toy.pt").string();
  net.Save(path);
  const RelocationNet loaded = RelocationNet::Load(path);
  EXPECT_EQ(loaded.image_options().channels, 6);
  EXPECT_EQ(loaded.scenes().at(0).name, "toy");
  EXPECT_EQ(loaded.scenes().at(0).x_max, 4);
  for (const RelocSample& s : Samples(5, 9, o)) {
    const RelocPrediction a = net.Predict(s.image), b = loaded.Predict(s.image);
    EXPECT_EQ(a.x, b.x);
    EXPECT_EQ(a.y, b.y);
    EXPECT_EQ(a.theta, b.theta);
  }

  // Missing, truncated, foreign files and wrong-size input are clear errors.
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message([&] { RelocationNet::Load((dir_ / "none.pt").string()); }).find("no such model file"),
            std::string::npos);
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream((dir_ / "half.pt").string(), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    std::ofstream((dir_ / "text.pt").string()) << "not a model\n";
  }
  EXPECT_NE(message([&] { RelocationNet::Load((dir_ / "half.pt").string()); }).find("truncated or damaged"),
            std::string::npos);
  EXPECT_NE(message([&] { RelocationNet::Load((dir_ / "text.pt").string()); }).find("truncated or damaged"),
            std::string::npos);
  EXPECT_NE(message([&] { loaded.Predict(std::vector<float>(10)); }).find("wrong size"), std::string::npos);
  // A saved model carries the checksum of its parameters, and its archive the CRC-32 of
  // every entry; flipped bytes are an error before libtorch parses anything, not a
  // network that answers garbage (nor a crash in libtorch's parser).
  EXPECT_TRUE(loaded.checksum_verified());
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    for (size_t i = 0; i < 64; ++i) bytes[bytes.size() / 2 + i] = static_cast<char>(bytes[bytes.size() / 2 + i] ^ 0x5a);
    std::ofstream((dir_ / "flipped.pt").string(), std::ios::binary) << bytes;
  }
  EXPECT_NE(message([&] { RelocationNet::Load((dir_ / "flipped.pt").string()); }).find("does not match its CRC-32"),
            std::string::npos)
      << message([&] { RelocationNet::Load((dir_ / "flipped.pt").string()); });
  // An entry's size in the archive's directory that its data does not fill: minizip
  // checks no CRC then, and libtorch would allocate the size (4 GB for the byte patched
  // here, as the model fuzz target found: tests/fuzz/regressions/model/directory-size-4gb).
  {
    std::ifstream in(path, std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    const size_t entry = bytes.rfind(std::string("PK\x01\x02", 4));
    ASSERT_NE(entry, std::string::npos);
    bytes[entry + 27] = static_cast<char>(0xff);  // the top byte of the entry's uncompressed size
    std::ofstream((dir_ / "sized.pt").string(), std::ios::binary) << bytes;
  }
  EXPECT_NE(message([&] { RelocationNet::Load((dir_ / "sized.pt").string()); }).find("or its size"), std::string::npos)
      << message([&] { RelocationNet::Load((dir_ / "sized.pt").string()); });
}

}  // namespace
}  // namespace semloc

namespace semloc {
namespace {

// Below a table of `trials` trials per method: each method's failed trials by what the
// scans say -- as many as it failed, split into late / look-alike / ruled out.
void ExpectFailuresAddUp(const std::string& table, int trials, size_t methods = 4, const char* what = "scans") {
  ASSERT_NE(table.find(std::string("Failed trials by what the ") + what + " say"), std::string::npos) << table;
  std::istringstream lines(table);
  std::map<std::string, int> successes, failed, classes;
  const std::regex success_row(R"(\| ([^|]+) \| (\d+)/)" + std::to_string(trials) + R"( \(.*)");
  const std::regex failure_row(R"(\| ([^|]+) \| (\d+) \| (\d+) \| (\d+) \| (\d+) \|)");
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_match(line, m, success_row)) successes[m[1]] = std::stoi(m[2]);
    if (std::regex_match(line, m, failure_row)) {
      failed[m[1]] = std::stoi(m[2]);
      classes[m[1]] = std::stoi(m[3]) + std::stoi(m[4]) + std::stoi(m[5]);
    }
  }
  ASSERT_EQ(successes.size(), methods) << table;
  for (const auto& [method, ok] : successes) {
    ASSERT_EQ(failed.count(method), 1u) << method;
    EXPECT_EQ(failed[method], trials - ok) << method;
    EXPECT_EQ(classes[method], failed[method]) << method;
  }
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

// A table's row of a method, from its name to the end of the line.
std::string MethodRow(const std::string& table, const std::string& method) {
  const size_t at = table.find("| " + method + " |");
  return at == std::string::npos ? std::string("missing") : table.substr(at, table.find('\n', at) - at);
}

// The site protocol in a camera scene: the semantic pipeline from nothing, with global
// initialisation, augmented MCL, and bearing resection as the relocalizer; no model.
TEST(RelocCommands, CameraScenesRunTheSiteProtocolWithBearingResection) {
  const fs::path dir = fs::temp_directory_path() / ("semloc_reloc_camera_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string rooms = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/rooms_semantic.yaml";
  harness::RelocEvalArgs eval;
  eval.scenarios = {rooms};
  eval.overrides = {"localization.filter.semantic.occlusion=true"};
  eval.sites = 2;
  eval.trials = 3;
  eval.trial_s = 6;
  eval.particles = 1000;
  eval.output = (dir / "camera.md").string();
  ASSERT_EQ(harness::RunRelocEval(eval), 0);
  const std::string table = ReadText(eval.output);
  EXPECT_NE(table.find("semloc run's semantic pipeline"), std::string::npos) << table;
  EXPECT_EQ(table.find("Relo-Net"), std::string::npos) << table;
  ExpectFailuresAddUp(table, 6, 3, "bearings");
  // Resection seeds the filter where the bearings put it: it succeeds at least as often
  // as the same filter from a uniform start, in the same trials.
  auto successes = [&](const std::string& method) {
    const std::string row = MethodRow(table, method);
    return row == "missing" ? -1 : std::stoi(row.substr(row.find(" | ") + 3));
  };
  EXPECT_GE(successes("Bearing resection + particle filter"), successes("Particle filter, global init")) << table;
  EXPECT_GE(successes("Particle filter, global init"), 0) << table;
  // On 2 workers: the same bytes.
  harness::RelocEvalArgs parallel = eval;
  parallel.jobs = 2;
  parallel.output = (dir / "camera_j2.md").string();
  ASSERT_EQ(harness::RunRelocEval(parallel), 0);
  EXPECT_EQ(ReadText(parallel.output), table);
  // The baselines alone: their rows, the same trial for trial.
  harness::RelocEvalArgs baselines = eval;
  baselines.baselines_only = true;
  baselines.output = (dir / "camera_baselines.md").string();
  ASSERT_EQ(harness::RunRelocEval(baselines), 0);
  const std::string b = ReadText(baselines.output);
  for (const char* method : {"Particle filter, global init", "Augmented MCL (alpha_slow/alpha_fast)"})
    EXPECT_EQ(MethodRow(b, method), MethodRow(table, method)) << method;
  EXPECT_EQ(MethodRow(b, "Bearing resection + particle filter"), "missing") << b;
  // A model, CNN queries or a laser scene beside the camera scene: errors that say why.
  auto error_of = [](const harness::RelocEvalArgs& args) {
    try {
      harness::RunRelocEval(args);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  harness::RelocEvalArgs with_model = eval;
  with_model.model = (dir / "none.pt").string();
  EXPECT_NE(error_of(with_model).find("needs no model"), std::string::npos) << error_of(with_model);
  harness::RelocEvalArgs endless = eval;
  endless.trial_s = 1e6;  // held in memory: bounded
  EXPECT_NE(error_of(endless).find("--trial-s"), std::string::npos) << error_of(endless);
  harness::RelocEvalArgs many = eval;
  many.sites = 100000, many.trials = 100000;
  EXPECT_NE(error_of(many).find("--sites x --trials"), std::string::npos) << error_of(many);
  harness::RelocEvalArgs queries = eval;
  queries.queries = 3;
  EXPECT_NE(error_of(queries).find("--queries"), std::string::npos) << error_of(queries);
  harness::RelocEvalArgs mixed = eval;
  mixed.overrides.clear();  // (a semantic key would be an error in the laser scene first)
  mixed.scenarios.push_back(std::string(SEMLOC_SOURCE_DIR) + "/scenarios/hall_symmetric.yaml");
  EXPECT_NE(error_of(mixed).find("hall_symmetric.yaml"), std::string::npos) << error_of(mixed);
  EXPECT_NE(error_of(mixed).find("one kind"), std::string::npos) << error_of(mixed);
  // Relo-Net trains on laser scenes only.
  harness::RelocTrainArgs train;
  train.scenarios = {rooms};
  train.output = (dir / "m.pt").string();
  EXPECT_THROW(harness::RunRelocTrain(train), InputError);
  EXPECT_FALSE(fs::exists(train.output));
  fs::remove_all(dir);
}

TEST(RelocCommands, TrainThenEvaluateWithTheTruePoseUpperBoundAndCheckTheScenes) {
  const fs::path dir = fs::temp_directory_path() / ("semloc_reloc_cli_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string hall = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/hall_symmetric.yaml";
  const std::string corridor = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/corridor_symmetric.yaml";
  harness::RelocTrainArgs train;
  train.scenarios = {hall};
  train.output = (dir / "m.pt").string();
  train.samples_per_scene = 64;
  train.epochs = 1;
  train.size_px = 16;
  train.m_per_px = 1.0;
  train.threads = 1;
  train.quiet = true;
  ASSERT_EQ(harness::RunRelocTrain(train), 0);
  EXPECT_TRUE(fs::exists(dir / "m.pt.loss.csv"));
  EXPECT_TRUE(fs::exists(dir / "m.pt.loss.png"));

  harness::RelocEvalArgs eval;
  eval.scenarios = {hall};
  eval.model = train.output;
  eval.sites = 2;
  eval.trials = 2;
  eval.trial_s = 6;
  eval.particles = 500;
  eval.output = (dir / "table.md").string();
  ASSERT_EQ(harness::RunRelocEval(eval), 0);
  std::ifstream in(eval.output);
  const std::string table((std::istreambuf_iterator<char>(in)), {});
  // Seeded around the true pose, the filter must lock on at every site.
  EXPECT_NE(table.find("| True pose as the seed + particle filter (upper bound) | 4/4 (100.0 [51.0, 100.0]) |"), std::string::npos) << table;
  EXPECT_NE(table.find("| A_1 | B_1 |"), std::string::npos);
  ExpectFailuresAddUp(table, 4);
  // On 2 workers: the same tables, byte for byte, but the measured inference time.
  {
    harness::RelocEvalArgs parallel = eval;
    parallel.jobs = 2;
    parallel.output = (dir / "table_j2.md").string();
    ASSERT_EQ(harness::RunRelocEval(parallel), 0);
    std::ifstream p(parallel.output);
    const std::string t((std::istreambuf_iterator<char>(p)), {});
    const std::regex timing("inference [0-9.]+ ms");
    EXPECT_EQ(std::regex_replace(t, timing, "inference _ ms"), std::regex_replace(table, timing, "inference _ ms"));
  }
  // The baselines alone, without a model: the same rows as in the full table, and no others.
  {
    harness::RelocEvalArgs baselines = eval;
    baselines.model.clear();
    baselines.baselines_only = true;
    baselines.output = (dir / "baselines.md").string();
    ASSERT_EQ(harness::RunRelocEval(baselines), 0);
    std::ifstream b(baselines.output);
    const std::string t((std::istreambuf_iterator<char>(b)), {});
    auto row = [](const std::string& text, const std::string& method) {
      const size_t at = text.find("| " + method + " |");
      return at == std::string::npos ? std::string("missing") : text.substr(at, text.find('\n', at) - at);
    };
    for (const char* method : {"Particle filter, global init", "Augmented MCL (alpha_slow/alpha_fast)"}) {
      EXPECT_EQ(row(t, method), row(table, method)) << method;
    }
    EXPECT_EQ(t.find("Relo-Net + particle filter |"), std::string::npos) << t;
    EXPECT_EQ(t.find("True pose as the seed"), std::string::npos) << t;
    baselines.baselines_only = false;  // and without --baselines the model is required
    EXPECT_THROW(harness::RunRelocEval(baselines), InputError);
  }
  // Several CNN queries: the filter starts at the last; more than the trial holds is an error.
  eval.queries = 3;
  ASSERT_EQ(harness::RunRelocEval(eval), 0);
  {
    std::ifstream q(eval.output);
    const std::string t((std::istreambuf_iterator<char>(q)), {});
    EXPECT_NE(t.find("asks the CNN at 3 scan(s) 1 s apart"), std::string::npos) << t;
  }
  eval.queries = 7;  // the 7th would be at 6 s: past the 6 s trial
  EXPECT_THROW(harness::RunRelocEval(eval), InputError);
  eval.queries = 1;

  // Replayed from a recorded dataset of the scene (`semloc sim`): the same four methods,
  // kidnapped at evenly spaced scans; a scene that is not among the scenarios is an error.
  const harness::SimArgs sim_args{hall, (dir / "data").string(), {"duration=12"}, false, true};
  ASSERT_EQ(harness::RunSimCommand(sim_args), 0);
  harness::RelocReplayArgs replay;
  replay.dataset = sim_args.output_dir;
  replay.scenarios = {hall};
  replay.scene = "hall_symmetric";
  replay.model = train.output;
  replay.kidnaps = 3;
  replay.scans = 40;
  replay.particles = 500;
  replay.output = (dir / "replay.md").string();
  ASSERT_EQ(harness::RunRelocReplay(replay), 0);
  {
    std::ifstream r(replay.output);
    const std::string t((std::istreambuf_iterator<char>(r)), {});
    EXPECT_NE(t.find("| True pose as the seed + particle filter (upper bound) | 3/3 (100.0 [43.9, 100.0]) |"), std::string::npos) << t;
    ExpectFailuresAddUp(t, 3);
  }
  replay.scene = "corridor_symmetric";
  EXPECT_THROW(harness::RunRelocReplay(replay), InputError);

  eval.scenarios = {corridor};
  try {
    harness::RunRelocEval(eval);
    FAIL() << "a model of another scene must be rejected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'hall_symmetric'"), std::string::npos) << e.what();
  }

  // The model as `semloc run`'s relocalizer: it re-seeds the filter at the start, and a
  // model of another scene is an error naming the key.
  harness::RunArgs run;
  run.scenario = hall;
  run.output_dir = (dir / "run").string();
  run.overrides = {"duration=20", "localization.reloc.model=" + train.output};
  run.quiet = true;
  ASSERT_EQ(harness::RunPipelineCommand(run), 0);
  std::ifstream metrics(dir / "run" / "metrics.json");
  const std::string m((std::istreambuf_iterator<char>(metrics)), {});
  const size_t at = m.find("\"relocalizations_s\": [");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(m.find_first_not_of(" \n", at + 22), m.find("0.", at + 22)) << m.substr(at, 80);  // first at t = 0
  // The README's protocol live: three queries 1 s apart seed the filter at the third,
  // through the same Relocalizer as reloc eval's trials.
  run.overrides = {"duration=20", "localization.reloc.model=" + train.output, "localization.reloc.queries=3",
                   "localization.filter.laser.verify.enabled=true"};
  run.output_dir = (dir / "run3").string();
  ASSERT_EQ(harness::RunPipelineCommand(run), 0);
  {
    std::ifstream j(dir / "run3" / "metrics.json");
    const nlohmann::json m3 = nlohmann::json::parse(j);
    ASSERT_FALSE(m3.at("relocalizations_s").empty());
    const double first = m3.at("relocalizations_s").at(0).get<double>();
    EXPECT_GE(first, 2.0);  // after the first query's scans and two 1 s intervals
    EXPECT_LT(first, 3.0);
  }
  run.scenario = corridor;
  try {
    harness::RunPipelineCommand(run);
    FAIL() << "a model of another scene must be rejected";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("localization.reloc.model"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// The room scenario's pipeline options under overrides, and the error they give ("" for none).
PipelineOptions ReadRoomOptions(const std::vector<std::string>& overrides) {
  return harness::ReadPipelineOptions(sim::ParseScenario(semloc::testing::RoomScenarioYaml(), "room.yaml", overrides));
}

std::string RoomOptionsError(const std::vector<std::string>& overrides) {
  try {
    ReadRoomOptions(overrides);
  } catch (const InputError& e) {
    return std::string(e.what());
  }
  return std::string();
}

TEST(FusedMethod, ReadsBothModelsAndNamesWhatItCannotDo) {
  const auto read = ReadRoomOptions;
  const auto error_of = RoomOptionsError;
  const PipelineOptions o = read({"localization.method=fused", "localization.filter.laser.max_beams=30",
                                  "localization.filter.semantic.bearing_sigma=0.1"});
  EXPECT_EQ(o.method, "fused");
  EXPECT_EQ(o.laser.max_beams, 30);
  EXPECT_EQ(o.semantic.bearing_sigma_rad, 0.1);
  // method: fused's own defaults: box centres, a geometric mean of weight 0.3; the
  // semantic method keeps the seed's product; either can be set.
  EXPECT_EQ(o.semantic.fusion, Fusion::kGeometricMean);
  EXPECT_EQ(o.semantic.smoothing_lambda, 0.3);
  EXPECT_TRUE(o.semantic.box_centre);
  const PipelineOptions semantic = read({});
  EXPECT_EQ(semantic.semantic.fusion, Fusion::kProduct);
  EXPECT_FALSE(semantic.semantic.box_centre);
  const PipelineOptions product = read({"localization.method=fused", "localization.filter.semantic.fusion=product",
                                        "localization.filter.semantic.box_centre=false"});
  EXPECT_EQ(product.semantic.fusion, Fusion::kProduct);
  EXPECT_FALSE(product.semantic.box_centre);
  EXPECT_TRUE(o.feature_points);  // the room has synthetic features
  EXPECT_NE(error_of({"localization.method=fused", "sensors.laser.enabled=false"}).find("sensors.camera and sensors.laser"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=fused", "sensors.camera.enabled=false", "sensors.features.enabled=false"}).find("sensors.camera and sensors.laser"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=fused", "localization.filter.laser.verify.enabled=true"})
                .find("localization.filter.laser.verify.enabled': only with method: laser (this scenario runs method: fused)"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=fused", "localization.reloc.model=none.pt"})
                .find("only with method: laser (this scenario runs method: fused)"),
            std::string::npos);
}

TEST(SemanticImuOptions, GyroBiasKeysAreReadAndNamedWhenWrong) {
  const PipelineOptions o = ReadRoomOptions({"localization.filter.semantic.imu.gyro_bias_sigma=0.02",
                                             "localization.filter.semantic.imu.gyro_bias_walk=0.01"});
  EXPECT_EQ(o.semantic.gyro_bias_sigma_rad_s, 0.02);
  EXPECT_EQ(o.semantic.gyro_bias_walk_rad_s_sqrt_s, 0.01);
  EXPECT_EQ(ReadRoomOptions({}).semantic.gyro_bias_sigma_rad_s, 0.0);  // off unless asked for
  EXPECT_NE(RoomOptionsError({"localization.filter.semantic.imu.gyro_bias_sigma=-1"})
                .find("key 'localization.filter.semantic.imu.gyro_bias_sigma': Violated constraint: "
                      "semantic.gyro_bias_sigma_rad_s in [0, 1]"),
            std::string::npos)
      << RoomOptionsError({"localization.filter.semantic.imu.gyro_bias_sigma=-1"});
  EXPECT_NE(RoomOptionsError({"localization.filter.semantic.imu.gyro_bias_walk=2"})
                .find("key 'localization.filter.semantic.imu.gyro_bias_walk'"),
            std::string::npos);
}

TEST(ResectionOptions, ReadForTheCameraMethodsAndNamedWhenWrong) {
  const auto read = ReadRoomOptions;
  const auto error_of = RoomOptionsError;
  const PipelineOptions o = read({"localization.resection.enabled=true", "localization.resection.modes=4",
                                  "localization.resection.confirm_nats=0", "localization.resection.check_frames=30",
                                  "localization.resection.accumulate=true"});
  EXPECT_TRUE(o.resection.enabled);
  EXPECT_EQ(o.resection.modes, 4);
  EXPECT_EQ(o.resection.confirm_nats, 0.0);
  EXPECT_EQ(o.resection.check_frames, 30);
  EXPECT_TRUE(o.resection.accumulate);
  EXPECT_FALSE(read({"localization.resection.enabled=true"}).resection.accumulate);
  EXPECT_NE(error_of({"localization.resection.accumulate=3"}).find("localization.resection.accumulate"),
            std::string::npos);
  EXPECT_TRUE(read({"localization.method=fused", "localization.resection.enabled=true"}).resection.enabled);
  EXPECT_NE(error_of({"localization.method=laser", "localization.resection.enabled=true"})
                .find("localization.resection.enabled': only with method: semantic or fused"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.resection.modes=0"}).find("localization.resection.modes"), std::string::npos);
  EXPECT_NE(error_of({"localization.resection.lost_fraction=0"}).find("localization.resection.lost_fraction"),
            std::string::npos);
}

TEST(SemanticOptions, TheBearingLikelihoodsWallsAndMissesAreReadAndNamedWhenWrong) {
  const auto read = ReadRoomOptions;
  const auto error_of = RoomOptionsError;
  const PipelineOptions o =
      read({"localization.filter.semantic.occlusion=true", "localization.filter.semantic.occlusion_cell=0.5",
            "localization.filter.semantic.occlusion_height=2", "localization.filter.semantic.detection_prob=0.4",
            "localization.filter.semantic.miss_gate=0.1"});
  EXPECT_TRUE(o.semantic.occlusion);
  EXPECT_EQ(o.semantic.occlusion_cell_m, 0.5);
  EXPECT_EQ(o.semantic.occlusion_height_m, 2.0);
  EXPECT_EQ(o.semantic.detection_prob, 0.4);
  EXPECT_EQ(o.semantic.miss_gate_rad, 0.1);
  EXPECT_FALSE(read({}).semantic.occlusion);  // off by default: the seed's model
  EXPECT_EQ(read({}).semantic.detection_prob, 0.0);
  for (const std::string key : {"occlusion_cell=0.001", "detection_prob=1", "miss_gate=4"}) {
    EXPECT_NE(error_of({"localization.filter.semantic." + key}).find("localization.filter.semantic." +
                                                                      key.substr(0, key.find('='))),
              std::string::npos)
        << key;
  }
  // A table too large for the map is an error naming the key, before any filter is built.
  EXPECT_NE(error_of({"localization.filter.semantic.occlusion=true", "localization.filter.semantic.occlusion_cell=0.01",
                      "world.walls=[{points: [[-1, -1], [3000, -1], [3000, 3000], [-1, 3000], [-1, -1]]}]"})
                .find("localization.filter.semantic.occlusion_cell': the occlusion table"),
            std::string::npos)
      << error_of({"localization.filter.semantic.occlusion=true", "localization.filter.semantic.occlusion_cell=0.01",
                   "world.walls=[{points: [[-1, -1], [3000, -1], [3000, 3000], [-1, 3000], [-1, -1]]}]"});
}

TEST(LaserMethod, OptionErrorsNameTheKey) {
  const auto error_of = RoomOptionsError;
  EXPECT_EQ(error_of({"localization.method=laser"}), "");
  EXPECT_NE(error_of({"localization.method=sonar"}).find("localization.method"), std::string::npos);
  EXPECT_NE(error_of({"localization.method=laser", "sensors.odometry.enabled=false"}).find("wheel odometry"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=laser", "localization.feature_points=true"}).find("feature_points"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.reloc.model=none.pt"}).find("localization.reloc.model"), std::string::npos);
  // A key that does nothing for the method is an error naming it, both ways.
  EXPECT_NE(error_of({"localization.filter.laser.max_beams=30"}).find("localization.filter.laser.max_beams': only with method: laser"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=laser", "localization.filter.semantic.bearing_sigma=0.1"})
                .find("localization.filter.semantic.bearing_sigma': only with method: semantic"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=laser", "localization.filter.semantic.imu.gyro_noise=0.1"})
                .find("localization.filter.semantic.imu': only with method: semantic"),
            std::string::npos);
  // A particle count beyond its bound, unless allow_large.
  EXPECT_NE(error_of({"localization.filter.particles=1000000000"})
                .find("localization.filter.particles': expected at most 10000000 (allow_large: true lifts the bound)"),
            std::string::npos);
  EXPECT_EQ(error_of({"localization.filter.initial_particles=20000000", "allow_large=true"}), "");
  // A key of the flat layout the filter: block replaced says where it went.
  EXPECT_NE(error_of({"localization.particles=500"})
                .find("localization.particles': moved to localization.filter.particles"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.motion.odom_alpha1=0.1"}).find("moved to localization.filter.odometry"),
            std::string::npos);
  // Every struct's IsValid, also of the front end's options.
  EXPECT_NE(error_of({"localization.tracker.min_track_length=0"}).find("localization.tracker.min_track_length"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.filter.cluster_cell_theta=0.2"}).find("only with estimate: clusters or kld.enabled"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.filter.estimate=clusters", "localization.filter.cluster_cell_theta=7"})
                .find("Violated constraint: filter.cluster_cell_theta_rad in (0, 2 pi]"),
            std::string::npos);
  EXPECT_EQ(error_of({"localization.method=laser", "localization.filter.odometry.alpha1=0.1"}), "");
  // The structs' own IsValid, at the key that set the field.
  EXPECT_NE(error_of({"localization.filter.augmented.alpha_slow=0.5", "localization.filter.augmented.alpha_fast=0.1"})
                .find("Violated constraint: filter.alpha_fast > alpha_slow"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=laser", "localization.reloc.model=/nonexistent.pt"}).find("no such model"),
            std::string::npos);
  EXPECT_EQ(error_of({"localization.method=laser", "localization.filter.mode_switch_ratio=2"}), "");
  EXPECT_NE(error_of({"localization.method=laser", "localization.filter.mode_switch_ratio=0.5"})
                .find("localization.filter.mode_switch_ratio"),
            std::string::npos);
  EXPECT_EQ(error_of({"localization.method=laser", "localization.filter.laser.verify.enabled=true"}), "");
  EXPECT_NE(error_of({"localization.method=laser", "localization.filter.laser.verify.sigma_hit=0"})
                .find("localization.filter.laser.verify.sigma_hit"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=laser", "localization.filter.laser.verify.drop_nats=1"})
                .find("localization.filter.laser.verify.drop_nats"),
            std::string::npos);
  EXPECT_NE(error_of({"localization.method=laser", "localization.filter.laser.verify.window=10"})
                .find("localization.filter.laser.verify.window"),
            std::string::npos);  // an unknown key
}

TEST(Relocalizer, ReseedsAtTheStartAndAfterAKidnap) {
  // The laser pipeline with an injected relocalizer that knows the pose (a test oracle;
  // the harness plugs Relocation-Net in here). Without it and without random particles
  // the filter does not find the kidnapped robot; with it, it does within seconds.
  const sim::Scenario s = sim::ParseScenario(
      semloc::testing::RoomScenarioYaml(), "room.yaml",
      {"duration=16", "localization.method=laser", "localization.filter.particles=1000",
       "localization.filter.augmented.alpha_fast=0", "trajectory.kidnaps=[{t: 8.0, to: [8.0, 6.0, 0.0], resume: 2}]"});
  auto run = [&](bool relocalize, std::vector<double>* error_after, int* relocalizations) {
    PipelineOptions o = harness::ReadPipelineOptions(s);
    sim::Simulator simulator(s);
    Eigen::Vector3d truth = Eigen::Vector3d::Zero();
    if (relocalize) {
      o.relocalizer_predictor = [&truth](const std::vector<const LaserScan*>&) {
        RelocPrediction p;
        p.scene_probabilities = {1.0};
        p.modes = {{truth.x() + 0.3, truth.y() - 0.2, truth.z() + 0.05, 1.0}};
        p.x = p.modes[0].x, p.y = p.modes[0].y, p.theta = p.modes[0].theta;
        return p;
      };
    }
    const std::unique_ptr<Localizer> pipeline = MakeLocalizer(s.world, o);
    SensorFrame f;
    *relocalizations = 0;
    while (simulator.Next(&f)) {
      const GroundTruthPose& g = simulator.truth();
      truth = {g.position.x(), g.position.y(), g.yaw};
      const FrameEstimate e = pipeline->Process(f);
      *relocalizations += e.relocalized;
      if (f.t > 11.0) error_after->push_back(std::hypot(e.pose.x - truth.x(), e.pose.y - truth.y()));
    }
  };
  std::vector<double> with, without;
  int n_with = 0, n_without = 0;
  run(true, &with, &n_with);
  run(false, &without, &n_without);
  EXPECT_GE(n_with, 2);  // at the start, and after the kidnap
  EXPECT_EQ(n_without, 0);
  ASSERT_FALSE(with.empty());
  double mean_with = 0, mean_without = 0;
  for (double e : with) mean_with += e / with.size();
  for (double e : without) mean_without += e / without.size();
  EXPECT_LT(mean_with, 0.3);
  EXPECT_GT(mean_without, 1.0);
}

TEST(Relocalizer, GuessesThatAreNotNumbersOrNotInTheFreeSpaceSeedNothingAndAreCounted) {
  const sim::Scenario s = sim::ParseScenario(semloc::testing::RoomScenarioYaml(), "room.yaml",
                                             {"duration=4", "localization.method=laser", "localization.filter.particles=500"});
  for (const double bad_x : {std::nan(""), 1e6, 0.0}) {  // NaN; far outside; on the west wall (x = 0)
    PipelineOptions o = harness::ReadPipelineOptions(s);
    o.relocalizer_predictor = [bad_x](const std::vector<const LaserScan*>&) {
      RelocPrediction p;
      p.scene_probabilities = {1.0};
      p.modes = {{bad_x, 4.0, 0.0, 1.0}};
      p.x = p.modes[0].x, p.y = p.modes[0].y, p.theta = p.modes[0].theta;
      return p;
    };
    const std::unique_ptr<Localizer> pipeline = MakeLocalizer(s.world, o);
    sim::Simulator simulator(s);
    SensorFrame f;
    int relocalized = 0;
    while (simulator.Next(&f)) {
      const FrameEstimate e = pipeline->Process(f);
      relocalized += e.relocalized;
      EXPECT_TRUE(std::isfinite(e.pose.x) && std::isfinite(e.pose.y)) << bad_x;
    }
    EXPECT_EQ(relocalized, 0) << bad_x;
    EXPECT_GE(pipeline->rejected_relocalizer_modes(), 1) << bad_x;
  }
}

}  // namespace
}  // namespace semloc
