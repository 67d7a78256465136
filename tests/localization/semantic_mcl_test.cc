// SemanticMcl on a known room, and the composed pipeline through camera blackouts.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include "core/angles.h"
#include "localization/mcl/semantic_mcl.h"
#include "localization/localizer.h"

namespace semloc {
namespace {

FloorPlan Room() {
  FloorPlan p;
  p.walls.push_back({{{0, 0}, {10, 0}, {10, 8}, {0, 8}, {0, 0}}, 3.0});
  const char* classes[] = {"door", "window", "board", "table", "chair", "door", "window"};
  const double xy[][2] = {{0, 2}, {5, 8}, {10, 4}, {3, 4}, {7, 3}, {6, 0}, {1, 8}};
  for (int i = 0; i < 7; ++i) {
    MapObject o;
    o.class_name = classes[i];
    o.x = xy[i][0], o.y = xy[i][1];
    p.objects.push_back(o);
  }
  return p;
}

std::vector<BearingObservation> Observe(const FloorPlan& map, double x, double y, double th) {
  std::vector<BearingObservation> z;
  for (const MapObject& o : map.objects) z.push_back({o.class_name, AngleDiff(std::atan2(o.y - y, o.x - x), th)});
  return z;
}

TEST(SemanticMcl, ConvergesFromGlobalInitialisationOnExactBearings) {
  const FloorPlan map = Room();
  FilterOptions filter;
  SemanticMclOptions options;
  filter.particles = 3000;
  SemanticMcl mcl(map, filter, options);
  mcl.InitializeUniform();
  for (int k = 0; k < 30; ++k) {
    mcl.PredictImu({}, k * 0.1, (k + 1) * 0.1);  // standing still: diffusion only
    mcl.Update(Observe(map, 4.0, 5.5, 0.7));
    mcl.ResampleIfNeeded();
  }
  const PoseEstimate e = mcl.Estimate();
  EXPECT_NEAR(e.x, 4.0, 0.15);
  EXPECT_NEAR(e.y, 5.5, 0.15);
  EXPECT_NEAR(AngleDiff(e.theta, 0.7), 0.0, 0.05);
}

// filter.semantic.box_centre on known geometry: a 3 m board (5 cm deep) seen from 1.5 m at
// 45 degrees off its normal. Its box's centre is the bisector of the directions to the
// near face's two ends, 22.5 degrees (less the depth's share) from the board's centre;
// the likelihood peaks there with box_centre, at the centre without. From a particle
// standing on a table's footprint the table is no candidate.
TEST(SemanticMcl, BoxCentreIsTheBisectorOfTheSilhouettesEnds) {
  FloorPlan map;
  map.walls.push_back({{{-5, -5}, {5, -5}, {5, 5}, {-5, 5}, {-5, -5}}, 3.0});
  MapObject board;
  board.class_name = "board", board.size = {3.0, 0.05, 1.2};
  map.objects.push_back(board);
  const double x = 1.5 * std::sin(kPi / 4), y = 1.5 * std::cos(kPi / 4), th = 0.3;
  const double end1 = std::atan2(0.025 - y, 1.5 - x), end2 = std::atan2(0.025 - y, -1.5 - x);
  const double box = end1 + AngleDiff(end2, end1) / 2 - th, centre = std::atan2(-y, -x) - th;
  EXPECT_NEAR(std::abs(AngleDiff(centre, box)), 0.3927, 0.005);  // 22.5 degrees
  FilterOptions filter;
  filter.particles = 10;
  SemanticMclOptions o;
  SemanticMcl seed_model(map, filter, o);
  o.box_centre = true;
  SemanticMcl box_model(map, filter, o);
  auto at = [&](const SemanticMcl& m, double bearing) { return m.LogLikelihood({{"board", bearing}}, x, y, th); };
  const double peak = at(seed_model, centre);  // a bearing straight at the predicted direction
  EXPECT_NEAR(at(box_model, box), peak, 1e-9);
  // 0.39 rad off: kappa (1 - cos) = 30 nats down, on the outlier floor log(eps / 2 pi).
  const double outlier_floor = std::log(o.outlier_prob / kTwoPi);
  EXPECT_NEAR(at(box_model, centre), outlier_floor, 1e-6);
  EXPECT_NEAR(at(seed_model, box), outlier_floor, 1e-6);
  for (const double d : {-0.01, 0.01}) EXPECT_LT(at(box_model, box + d), at(box_model, box));
  // On a table's footprint: no box, as if out of range (a 90-degree error).
  MapObject table;
  table.class_name = "table", table.x = 3, table.y = 3, table.size = {1.4, 0.7, 0.75};
  map.objects = {table};
  SemanticMcl on_table(map, filter, o);
  EXPECT_NEAR(on_table.LogLikelihood({{"table", 0.0}}, 3.2, 3.1, 0.0), outlier_floor, 1e-6);
  EXPECT_NEAR(on_table.LogLikelihood({{"table", kPi / 2}}, 3.0, 2.0, 0.0), peak, 1e-9);  // from beside it: seen
}

// filter.semantic.drift_sigma: each particle's drift of an object is the Kalman filter of
// a first-order Gauss-Markov process observed through the bearing's residual. A camera
// standing still sees an object 0.03 rad off where the map puts it, frame after frame:
// every particle's drift mean and variance follow a scalar Kalman filter's, written out
// here; the bare-pose likelihood uses the stationary drift.
TEST(SemanticMcl, DriftIsEachParticlesKalmanFilterOfTheBearingsOffset) {
  FloorPlan map;
  map.walls.push_back({{{-5, -5}, {5, -5}, {5, 5}, {-5, 5}, {-5, -5}}, 3.0});
  MapObject board;
  board.class_name = "board", board.x = 3;
  map.objects.push_back(board);
  FilterOptions filter;
  filter.particles = 20;
  filter.alpha_fast = 0;
  SemanticMclOptions o;
  o.drift_sigma_rad = 0.05, o.drift_tau_s = 1.0, o.bearing_sigma_rad = 0.02;
  SemanticMcl mcl(map, filter, o);
  mcl.InitializeGaussian(0, 0, 0, 0, 0);  // every particle at the camera's pose
  const double offset = 0.03, dt = 1.0 / 15, w2 = 0.02 * 0.02, s2 = 0.05 * 0.05;
  double mean = 0, var = s2;
  for (int k = 0; k < 30; ++k) {
    mcl.PredictOdometry({k * dt, 0, 0, 0}, {(k + 1) * dt, 0, 0, 0});  // standing still
    ASSERT_TRUE(mcl.Update({{"board", offset}}));
    const double phi = std::exp(-dt / o.drift_tau_s);
    mean *= phi, var = phi * phi * var + s2 * (1 - phi * phi);
    const double gain = var / (var + w2);
    mean += gain * (offset - mean), var *= 1 - gain;
    for (int i = 0; i < mcl.size(); ++i) {
      ASSERT_NEAR(mcl.Drift(i, 0)[0], mean, 1e-9) << k;
      ASSERT_NEAR(mcl.Drift(i, 0)[1], var, 1e-12) << k;
    }
  }
  EXPECT_GT(mean, 0.8 * offset);  // the offset is the drift's, not a pose error
  const double kappa = 1 / (s2 + w2);
  EXPECT_NEAR(mcl.LogLikelihood({{"board", 0.0}}, 0, 0, 0),
              std::log((1 - o.outlier_prob) * std::sqrt(kappa / kTwoPi) + o.outlier_prob / kTwoPi), 1e-12);
  EXPECT_THROW(mcl.Drift(0, 1), std::out_of_range);
  o.drift_sigma_rad = 0;
  EXPECT_EQ(SemanticMcl(map, filter, o).Drift(0, 0), (std::array<double, 2>{0, 0}));
}

TEST(SemanticMcl, AFalsePositiveDoesNotKillTheTrueHypothesis) {
  const FloorPlan map = Room();
  for (Fusion fusion : {Fusion::kProduct, Fusion::kGeometricMean}) {
    FilterOptions filter;
    SemanticMclOptions options;
    filter.particles = 2000;
    options.fusion = fusion;
    filter.alpha_fast = 0;
    SemanticMcl mcl(map, filter, options);
    mcl.InitializeGaussian(4.0, 5.5, 0.7, 0.05, 0.02);
    auto z = Observe(map, 4.0, 5.5, 0.7);
    z.push_back({"chair", 2.5});  // no chair in that direction
    z.push_back({"board", -1.0});
    mcl.Update(z);
    EXPECT_GT(mcl.EffectiveSampleSize(), 100);  // weights did not all collapse
    mcl.ResampleIfNeeded();
    const PoseEstimate e = mcl.Estimate();
    EXPECT_NEAR(e.x, 4.0, 0.1);
    EXPECT_NEAR(e.y, 5.5, 0.1);
  }
}

TEST(SemanticMcl, ImuPredictionMovesParticlesByTheIntegratedMotion) {
  const FloorPlan map = Room();
  FilterOptions filter;
  SemanticMclOptions options;
  filter.particles = 500;
  options.gyro_noise_rad_sqrt_s = options.velocity_noise_m_s_sqrt_s = options.position_noise_m_sqrt_s = 0;
  options.initial_speed_sigma_m_s = 0;
  SemanticMcl mcl(map, filter, options);
  mcl.InitializeGaussian(2, 2, kPi / 2, 0, 0);
  std::vector<ImuSample> imu;
  for (int i = 1; i <= 200; ++i) imu.push_back({i * 0.005, {0, 0, 0.5}, {1.0, 0, 9.81}});  // 1 m/s^2 forward, turning
  mcl.PredictImu(imu, 0.0, 1.0);
  // Analytic: heading pi/2 + 0.5 t; position = integral of integral of a(t).
  double x = 2, y = 2, vx = 0, vy = 0;
  for (int i = 0; i < 100000; ++i) {
    const double t = (i + 0.5) * 1e-5, h = kPi / 2 + 0.5 * t;
    vx += std::cos(h) * 1e-5, vy += std::sin(h) * 1e-5;
    x += vx * 1e-5, y += vy * 1e-5;
  }
  const PoseEstimate e = mcl.Estimate();
  EXPECT_NEAR(e.x, x, 2e-3);
  EXPECT_NEAR(e.y, y, 2e-3);
  EXPECT_NEAR(e.theta, kPi / 2 + 0.5, 1e-9);
}

// filter.semantic.imu.gyro_bias_sigma: a robot standing still whose gyro reads a
// constant 0.1 rad/s. With the bias as a state the cloud's weighted mean bias comes to
// the gyro's and the heading stays where the exact bearings put it, also from a bias
// that starts at 0 (gyro_bias_sigma 0, a walk only); without the state the cloud turns
// with the gyro between frames and the bearings pull it back: its heading lags.
TEST(SemanticMcl, GyroBiasIsEstimatedFromTheBearings) {
  const FloorPlan map = Room();
  const double x = 4.0, y = 5.5, th = 0.7, bias = 0.1, frame_s = 1.0 / 15;
  auto run = [&](double bias_sigma, double bias_walk, double* mean_bias) {
    FilterOptions filter;
    filter.particles = 2000;
    SemanticMclOptions options;
    options.gyro_bias_sigma_rad_s = bias_sigma;
    options.gyro_bias_walk_rad_s_sqrt_s = bias_walk;
    SemanticMcl mcl(map, filter, options);
    mcl.InitializeGaussian(x, y, th, 0.05, 0.02);
    double heading_error = 0;
    int n = 0;
    for (int k = 0; k < 300; ++k) {  // 20 s
      std::vector<ImuSample> imu;
      for (int i = 1; i <= 13; ++i) imu.push_back({k * frame_s + i * frame_s / 13, {0, 0, bias}, {0, 0, 9.81}});
      mcl.PredictImu(imu, k * frame_s, (k + 1) * frame_s);
      mcl.Update(Observe(map, x, y, th));
      mcl.ResampleIfNeeded();
      if (k >= 150) heading_error += std::abs(AngleDiff(mcl.Estimate().theta, th)), ++n;  // the last 10 s
    }
    double sum = 0;
    *mean_bias = 0;
    for (int i = 0; i < mcl.size(); ++i) *mean_bias += mcl.weights()[i] * mcl.GyroBias(i), sum += mcl.weights()[i];
    *mean_bias /= sum;
    return heading_error / n;
  };
  double with_bias = 0, without_bias = 0, walk_bias = 0;
  const double with_error = run(0.05, 0.01, &with_bias), without_error = run(0, 0, &without_bias);
  const double walk_error = run(0, 0.01, &walk_bias);  // a bias that starts at 0 and wanders
  EXPECT_NEAR(with_bias, bias, 0.005);
  EXPECT_EQ(without_bias, 0.0);
  EXPECT_LT(with_error, 0.002);  // measured 0.0004 rad
  EXPECT_GT(without_error, 0.01);  // measured 0.025 rad: the bias times about a quarter of a second
  EXPECT_LT(with_error, 0.1 * without_error);
  EXPECT_NEAR(walk_bias, bias, 0.005);  // measured 0.098: the walk alone finds it within the first 10 s
  EXPECT_LT(walk_error, 0.1 * without_error);
}

// The IMU motion model written out as a serial loop of Normal() calls, for one IMU
// sample (whose preintegration is exact: heading 0 at its start): PredictImu's
// particles are these bits for any thread count, with and without the gyro bias state,
// and the filter's stream ends where this loop's does.
TEST(SemanticMcl, ImuPredictionIsTheSerialLoopBitForBitForAnyThreadCount) {
  const FloorPlan map = Room();
  const double t0 = 1.0, t1 = t0 + 1.0 / 15, ts = t0 + 0.004, w = 0.3, ax = 0.7, ay = -0.2;
  const std::vector<ImuSample> imu = {{ts, {0, 0, w}, {ax, ay, 9.81}}};
  for (const bool bias : {false, true}) {
    auto make = [&](int threads) {
      FilterOptions filter;
      filter.particles = 1001;  // odd: five draws a particle leave the stream's spare over
      filter.threads = threads;
      SemanticMclOptions options;
      options.initial_speed_sigma_m_s = 0.5;
      if (bias) options.gyro_bias_sigma_rad_s = 0.05, options.gyro_bias_walk_rad_s_sqrt_s = 0.01;
      auto mcl = std::make_unique<SemanticMcl>(map, filter, options);
      mcl->InitializeGaussian(4, 5, 0.5, 1.0, 1.0);
      return mcl;
    };
    const auto reference = make(1);
    const int n = reference->size();
    const SemanticMclOptions& o = reference->options();
    ParticleCloud& ref = *reference->cloud();
    std::vector<double> x = ref.x, y = ref.y, th = ref.theta, vx = ref.vx, vy = ref.vy, b(n);
    for (int i = 0; i < n; ++i) b[i] = reference->GyroBias(i);
    Rng serial = *ref.rng();
    const double dt = ts - t0, T = t1 - t0;
    const double dpx = 0 * dt + 0.5 * ax * dt * dt, dpy = 0 * dt + 0.5 * ay * dt * dt, dvx = ax * dt, dvy = ay * dt;
    const double dth = w * dt;
    const double sp = o.position_noise_m_sqrt_s * std::sqrt(T), sv = o.velocity_noise_m_s_sqrt_s * std::sqrt(T);
    const double sg = o.gyro_noise_rad_sqrt_s * std::sqrt(T), sb = o.gyro_bias_walk_rad_s_sqrt_s * std::sqrt(T);
    for (int i = 0; i < n; ++i) {
      const double c = std::cos(th[i]), s = std::sin(th[i]);
      x[i] += vx[i] * T + c * dpx - s * dpy + serial.Normal(sp);
      y[i] += vy[i] * T + s * dpx + c * dpy + serial.Normal(sp);
      vx[i] += c * dvx - s * dvy + serial.Normal(sv);
      vy[i] += s * dvx + c * dvy + serial.Normal(sv);
      if (!bias) {
        th[i] = WrapAngle(th[i] + dth + serial.Normal(sg));
      } else {
        th[i] = WrapAngle(th[i] + (dth - b[i] * T) + serial.Normal(sg));
        b[i] += serial.Normal(sb);
      }
    }
    for (int threads : {1, 2, 3}) {
      const auto mcl = make(threads);
      mcl->PredictImu(imu, t0, t1);
      const ParticleCloud& p = *mcl->cloud();
      for (int i = 0; i < n; ++i) {
        const std::string at = "bias " + std::to_string(bias) + " threads " + std::to_string(threads) +
                               " particle " + std::to_string(i);
        ASSERT_EQ(std::memcmp(&p.x[i], &x[i], sizeof(double)), 0) << at;
        ASSERT_EQ(std::memcmp(&p.y[i], &y[i], sizeof(double)), 0) << at;
        ASSERT_EQ(std::memcmp(&p.theta[i], &th[i], sizeof(double)), 0) << at;
        ASSERT_EQ(std::memcmp(&p.vx[i], &vx[i], sizeof(double)), 0) << at;
        ASSERT_EQ(std::memcmp(&p.vy[i], &vy[i], sizeof(double)), 0) << at;
        const double gb = mcl->GyroBias(i);
        ASSERT_EQ(std::memcmp(&gb, &b[i], sizeof(double)), 0) << at;
      }
      Rng after = serial;
      EXPECT_EQ(mcl->cloud()->rng()->Normal(), after.Normal()) << "bias " << bias << " threads " << threads;
      EXPECT_EQ(mcl->cloud()->rng()->Bits(), after.Bits()) << "bias " << bias << " threads " << threads;
    }
  }
}

TEST(Pipeline, NoDetectionsAndLongBlackoutsDoNotCrash) {
  const FloorPlan map = Room();
  PipelineOptions options;
  options.filter.particles = 300;
  const std::unique_ptr<Localizer> pipeline = MakeLocalizer(map, options);
  for (int k = 0; k < 100; ++k) {
    SensorFrame f;
    f.index = k;
    f.t = k / 15.0;
    if (k < 20 || k > 80) f.camera = CameraFrame{};  // frames 20..80: camera blackout
    const FrameEstimate e = pipeline->Process(f);
    EXPECT_TRUE(std::isfinite(e.pose.x) && std::isfinite(e.pose.y) && std::isfinite(e.pose.theta));
  }
}

}  // namespace
}  // namespace semloc
