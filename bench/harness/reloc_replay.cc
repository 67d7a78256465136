#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>

#include "bench/harness/plot.h"
#include "core/csv.h"
#include "bench/harness/progress.h"
#include "bench/harness/reloc.h"
#include "bench/harness/statistics.h"
#include "bench/harness/reloc_scene.h"
#include "bench/harness/reloc_table.h"
#include "bench/harness/reloc_trial.h"
#include "core/dataset.h"
#include "core/error.h"
#include "localization/reloc/relocation_net.h"

namespace semloc::harness {

int RunRelocReplay(const RelocReplayArgs& a) {
  if (a.kidnaps < 1 || a.scans < 2 || a.particles < 1 || a.queries < 1) {
    throw InputError("<command line>", 0, "--kidnaps, --particles, --queries: expected >= 1; --scans: expected >= 2");
  }
  const RelocationNet net = LoadModel(a.model);
  SetTorchThreads(a.threads);
  const auto scenes = ScenesOfModel(a.scenarios, a.overrides, net, a.model);
  int si = -1;
  for (size_t i = 0; i < scenes.size(); ++i)
    if (scenes[i]->scenario.name == a.scene) si = static_cast<int>(i);
  if (si < 0) throw InputError("<command line>", 0, "--scene: '" + a.scene + "' is not one of the scenarios");
  const Scene& sc = *scenes[si];
  // The dataset's scans, the odometry at each scan, and the poses that score them.
  DatasetReader reader(a.dataset);
  const std::vector<GroundTruthPose> gt = ReadGroundTruth(a.dataset);
  std::vector<LaserScan> scans;
  std::vector<OdomSample> odom;
  std::vector<Eigen::Vector3d> truth;
  std::optional<OdomSample> last_odom;
  SensorFrame f;
  for (size_t k = 0; reader.Next(&f); ++k) {
    if (!f.odom.empty()) last_odom = f.odom.back();
    if (!f.scan || !last_odom) continue;
    if (k >= gt.size()) throw InputError(a.dataset + "/groundtruth.tum", 0, "fewer poses than frames");
    scans.push_back(*f.scan);
    odom.push_back(*last_odom);
    truth.emplace_back(gt[k].position.x(), gt[k].position.y(), gt[k].yaw);
  }
  const int n = static_cast<int>(scans.size());
  if (n < a.scans) throw InputError(a.dataset, 0, "fewer scans (" + std::to_string(n) + ") than --scans");
  const double rate = (n - 1) / std::max(1e-9, scans.back().t - scans.front().t);
  std::string t;
  AppendF(&t, "Relocation on recorded scans (Table II/III form): %s in scene '%s', %d scans at %.2f scans/s; kidnapped "
              "at %d evenly spaced scans, each trial %d scans (%.1f s) from nothing; %d particles per filter; success = "
              "within 0.5 m and 10 deg over the last second. Model %s.\n\n",
          a.dataset.c_str(), a.scene.c_str(), n, rate, a.kidnaps, a.scans, a.scans / rate, a.particles,
          a.model.c_str());
  AppendProtocol(&t, a.queries, a.particles, a.initial_particles);
  AppendVerifier(&t, sc);
  CnnStats cnn;
  const MethodSettings settings{a.particles, a.initial_particles, a.seed_radius_m,
                                a.seed_half_angle_rad, a.min_mode_weight, a.queries, a.seed};
  std::vector<int> success(kMethods, 0);
  std::vector<std::vector<double>> converged(kMethods);
  std::vector<std::array<int, 3>> failed(kMethods, {0, 0, 0});
  std::vector<std::vector<bool>> outcomes(kMethods);
  Progress progress("semloc reloc replay", a.kidnaps, "kidnaps");
  for (int j = 0; j < a.kidnaps; ++j) {
    const size_t start = a.kidnaps == 1 ? 0 : static_cast<size_t>(j) * (n - a.scans) / (a.kidnaps - 1);
    const std::vector<LaserScan> s(scans.begin() + start, scans.begin() + start + a.scans);
    const std::vector<OdomSample> o(odom.begin() + start, odom.begin() + start + a.scans);
    const std::vector<Eigen::Vector3d> g(truth.begin() + start, truth.begin() + start + a.scans);
    const std::string stream = "reloc.replay." + a.scene + "." + std::to_string(j);
    for (int m = 0; m < kMethods; ++m) {
      const TrialOutcome r = RunMethod(static_cast<Method>(m), sc, si, {s, o, g, rate}, &net, settings, stream, &cnn);
      success[m] += r.success;
      outcomes[m].push_back(r.success);
      if (r.success) converged[m].push_back(r.converged_s);
      CountFailure(r, &failed[m]);
    }
    progress.Advance();
  }
  progress.Finish();
  AppendF(&t, "| Method | Success (%%, Wilson 95 %% interval) | mean time to converge (s) |\n|---|---|---|\n");
  for (int m = 0; m < kMethods; ++m) {
    double mean = 0;
    for (double c : converged[m]) mean += c / converged[m].size();
    const Interval share = WilsonInterval(success[m], a.kidnaps);
    AppendF(&t, "| %s | %d/%d (%s) |", MethodName(m), success[m], a.kidnaps,
            FormatInterval({100 * share.estimate, 100 * share.lo, 100 * share.hi, share.n}, "%.1f").c_str());
    AppendF(&t, converged[m].empty() ? " - |\n" : " %.1f |\n", mean);
  }
  t += "\n";
  AppendPairedByTrial(&t, outcomes);
  AppendFailures(&t, failed);
  AppendCnnSummary(&t, &cnn, a.threads, settings);
  PrintAndWrite(t, a.output);
  return 0;
}

}  // namespace semloc::harness
