#include <algorithm>
#include <array>
#include <atomic>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "bench/harness/plot.h"
#include "core/csv.h"
#include "bench/harness/progress.h"
#include "bench/harness/reloc.h"
#include "bench/harness/reloc_scene.h"
#include "bench/harness/reloc_table.h"
#include "bench/harness/reloc_trial.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/rng.h"
#include "localization/reloc/relocation_net.h"
#include "sim/relocation_data.h"
#include "sim/sensors/laser_model.h"
#include "sim/sensors/odometry_model.h"

namespace semloc::harness {

constexpr double kMaxTrialS = 600;
constexpr double kMaxTrials = 1e6;

int RunRelocEval(const RelocEvalArgs& a) {
  if (a.sites < 1 || a.trials < 1 || a.trial_s <= 0 || a.particles < 1 || a.queries < 1) {
    throw InputError("<command line>", 0, "--sites, --trials, --trial-s, --particles and --queries: expected > 0");
  }
  if (a.jobs < 0) throw InputError("<command line>", 0, "-j/--jobs: expected >= 0 (0: all cores)");
  // A trial's frames or scans, and the list of trials, are held in memory: bounded, as
  // every size from input is.
  if (a.trial_s > kMaxTrialS) {
    throw InputError("<command line>", 0, "--trial-s: expected at most " + std::to_string(static_cast<int>(kMaxTrialS)) +
                                              " s of turning at a site");
  }
  if (static_cast<double>(a.sites) * a.trials > kMaxTrials) {
    throw InputError("<command line>", 0, "--sites x --trials: expected at most " +
                                              std::to_string(static_cast<int>(kMaxTrials)) + " trials per scene");
  }
  if (a.particles > sim::kScenarioLimits.particles || a.initial_particles > sim::kScenarioLimits.particles) {
    throw InputError("<command line>", 0, "--particles, --initial-particles: expected at most " +
                                              std::to_string(sim::kScenarioLimits.particles));
  }
  const auto scenes = LoadScenes(a.scenarios, a.overrides, /*allow_camera=*/true);
  // Camera scenes relocalize by bearing resection, which needs no model.
  const bool camera = scenes.front()->camera;
  if (camera && !a.model.empty()) {
    throw InputError(a.model, 0, "--model: '" + scenes.front()->scenario.name +
                                     "' is a camera scene (localization.method: semantic): its relocalizer is bearing "
                                     "resection, which needs no model");
  }
  if (camera && a.queries != 1) throw InputError("<command line>", 0, "--queries: Relo-Net's; camera scenes have no CNN");
  if (!camera && !a.baselines_only && a.model.empty()) {
    throw InputError("<command line>", 0, "--model: required (a model from semloc reloc train), unless --baselines");
  }
  // The baselines (kGlobal, kAugmented: the methods before kReloNet) need no model; the others read it.
  const int methods = a.baselines_only ? kReloNet : camera ? kCameraMethods : kMethods;
  std::optional<RelocationNet> net;
  if (!camera && !a.baselines_only) {
    net.emplace(LoadModel(a.model));
    CheckScenesOfModel(scenes, *net, a.model);
  }
  SetTorchThreads(a.threads);
  std::string t;
  AppendF(&t, "Relocation trials (Table II/III analog): %d sites per scene, %d trials each, rotating in place at "
              "0.5 rad/s for %.0f s; %d particles per filter; success = within 0.5 m and 10 deg over the last second. ",
          a.sites, a.trials, a.trial_s, a.particles);
  if (camera) {
    t += methods > kReloNet ? "Camera scenes: bearing resection is the relocalizer.\n\n"
                            : "Camera scenes; the two baselines only (--baselines).\n\n";
  } else if (net) {
    AppendF(&t, "Relo-Net seeds within %.1f m and +-%.2f rad of its prediction%s. Model %s (%d channels, %d mode(s)).\n\n",
            a.seed_radius_m, a.seed_half_angle_rad,
            net->modes() > 1 || a.queries > 1
                ? " (of each mode of weight >= min-mode-weight, particles in proportion to the weights)" : "",
            a.model.c_str(), net->image_options().channels, net->modes());
  } else {
    t += "The two baselines only (--baselines): no model.\n\n";
  }
  AppendProtocol(&t, net ? a.queries : 0, a.particles, a.initial_particles, camera);
  const MethodSettings settings{a.particles, a.initial_particles, a.seed_radius_m,
                                a.seed_half_angle_rad, a.min_mode_weight, a.queries, a.seed};
  // Every trial (scene, site, trial) is independent -- its own random stream, its own
  // filters -- so they run on a pool of `jobs` workers; their outcomes are then counted
  // in the serial order, and the tables are the same bytes for any -j (but the CNN's
  // inference time, which is measured).
  struct Job {
    size_t scene, site;
    int trial;
  };
  struct Done {
    std::array<TrialOutcome, kMethods> outcome;
    Eigen::Vector3d truth = Eigen::Vector3d::Zero();
    CnnStats cnn;
  };
  std::vector<std::vector<Eigen::Vector2d>> sites(scenes.size());
  std::vector<Job> jobs;
  for (size_t si = 0; si < scenes.size(); ++si) {
    sites[si] = Sites(*scenes[si], a.sites);
    for (size_t k = 0; k < sites[si].size(); ++k)
      for (int j = 0; j < a.trials; ++j) jobs.push_back({si, k, j});
  }
  std::vector<Done> done(jobs.size());
  Progress progress("semloc reloc eval", static_cast<long>(jobs.size()), "trials");
  std::mutex progress_mutex;
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  auto worker = [&] {
    try {
      for (size_t i; (i = next++) < jobs.size();) {
        const Job& job = jobs[i];
        const Scene& sc = *scenes[job.scene];
        const std::string stream = "reloc.trial." + sc.scenario.name + "." + std::to_string(job.site) + "." +
                                   std::to_string(job.trial);
        if (camera) {
          const CameraTrial q = SimulateCameraTrial(sc, sites[job.scene][job.site], job.trial, a.seed, stream, a.trial_s);
          if (q.frames.empty()) throw InputError(sc.scenario.file, 0, "--trial-s: shorter than one camera frame");
          for (int m = 0; m < methods; ++m) done[i].outcome[m] = RunCameraMethod(static_cast<Method>(m), sc, q, settings, stream);
          done[i].truth = q.truth.back();
        } else {
          const sim::ScanSequence q = SiteTrial(sc, sites[job.scene][job.site], job.trial, a.seed, stream, a.trial_s);
          const TrialInput in{q.scans, q.odom, q.truth, sc.scenario.sensors.laser.rate_hz};
          for (int m = 0; m < methods; ++m) {
            done[i].outcome[m] = RunMethod(static_cast<Method>(m), sc, static_cast<int>(job.scene), in,
                                           net ? &*net : nullptr, settings, stream, &done[i].cnn);
          }
          done[i].truth = q.truth.back();
        }
        const std::lock_guard<std::mutex> lock(progress_mutex);
        progress.Advance();
      }
    } catch (...) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      if (!failure) failure = std::current_exception();
      next = jobs.size();
    }
  };
  const int workers = std::max(1, std::min<int>(a.jobs > 0 ? a.jobs : static_cast<int>(std::thread::hardware_concurrency()),
                                                static_cast<int>(jobs.size())));
  std::vector<std::thread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(worker);
  worker();
  for (std::thread& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  CnnStats cnn;
  size_t i = 0;
  for (size_t si = 0; si < scenes.size(); ++si) {
    const Scene& sc = *scenes[si];
    std::vector<std::vector<int>> success(methods, std::vector<int>(sites[si].size(), 0));
    std::vector<std::vector<double>> converged(methods);
    std::vector<std::array<int, 3>> failed(methods, {0, 0, 0});  // late, undecidable, ruled out
    std::vector<std::vector<bool>> outcomes(methods);
    for (size_t k = 0; k < sites[si].size(); ++k) {
      for (int j = 0; j < a.trials; ++j, ++i) {
        MergeCnnStats(done[i].cnn, &cnn);
        const Eigen::Vector3d& truth = done[i].truth;
        for (int m = 0; m < methods; ++m) {
          const TrialOutcome& r = done[i].outcome[m];
          success[m][k] += r.success;
          outcomes[m].push_back(r.success);
          if (r.success) converged[m].push_back(r.converged_s);
          CountFailure(r, &failed[m]);
          if (a.verbose && !r.success) {
            std::fprintf(stderr, "    %s trial %d, %s: truth (%.2f, %.2f, %.2f), ",
                         SiteName(static_cast<int>(k), static_cast<int>(si)).c_str(), j, MethodName(m, camera), truth.x(),
                         truth.y(), truth.z());
            if (r.wrong_scene) {
              std::fprintf(stderr, "the CNN classified its scans as another scene's\n");
              continue;
            }
            std::fprintf(stderr, "ended at (%.2f, %.2f, %.2f)", r.last.x, r.last.y, r.last.theta);
            if (r.ended_within) {
              std::fprintf(stderr, ", not held for the last second\n");
            } else {
              std::fprintf(stderr, ", truth's advantage %.1f\n", r.truth_advantage);
            }
          }
        }
      }
      std::fprintf(stderr, "  %s %s: global %d/%d, augmented %d/%d", sc.scenario.name.c_str(),
                   SiteName(static_cast<int>(k), static_cast<int>(si)).c_str(), success[0][k], a.trials, success[1][k],
                   a.trials);
      if (net) std::fprintf(stderr, ", Relo-Net %d/%d, true-pose seed %d/%d", success[2][k], a.trials, success[3][k], a.trials);
      if (camera && methods > kReloNet) std::fprintf(stderr, ", resection %d/%d", success[kReloNet][k], a.trials);
      std::fprintf(stderr, "\n");
    }
    AppendF(&t, "Scene %zu: %s\n\n", si + 1, sc.scenario.name.c_str());
    AppendVerifier(&t, sc);
    AppendSceneTable(&t, static_cast<int>(si), success, converged, static_cast<int>(sites[si].size()), a.trials, camera);
    t += "\n";
    if (methods > kReloNet) AppendPairedByTrial(&t, outcomes, camera);
    AppendFailures(&t, failed, camera);
  }
  if (net) AppendCnnSummary(&t, &cnn, a.threads, settings);
  PrintAndWrite(t, a.output);
  return 0;
}

}  // namespace semloc::harness
