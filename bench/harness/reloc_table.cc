#include "bench/harness/reloc_table.h"

#include <algorithm>
#include <cstdio>

#include "bench/harness/plot.h"
#include "bench/harness/statistics.h"
#include "core/csv.h"
#include "core/output_files.h"

namespace semloc::harness {

void AppendFailures(std::string* t, const std::vector<std::array<int, 3>>& failed, bool camera) {
  const char* what = camera ? "bearings" : "scans";
  AppendF(t, "Failed trials by what the %s say (advantage: the filter's %s log-likelihood summed over the trial at "
             "the truth's place minus at the place the filter ended, the true motion moved there, each at its best "
             "fit within a few cm):\n\n"
             "| Method | Failed | ended within the bound, not for the last second | at a look-alike the %s cannot "
             "rule out (advantage < ln 99) | at a place the %s rule out |\n|---|---|---|---|---|\n",
          what, camera ? "bearing" : "scan", what, what);
  for (size_t m = 0; m < failed.size(); ++m) {  // the methods run, in Method order
    const std::array<int, 3>& f = failed[m];
    AppendF(t, "| %s | %d | %d | %d | %d |\n", MethodName(static_cast<int>(m), camera), f[0] + f[1] + f[2], f[0],
            f[1], f[2]);
  }
  *t += "\n";
}

void AppendVerifier(std::string* t, const Scene& sc) {
  if (!sc.pipeline.laser_verifier.enabled) return;
  AppendF(t, "Every filter's modes are verified by scan matching in a sigma_hit %.2f m field (localization.filter.laser.verify, "
             "ModeVerifier).\n\n", sc.pipeline.laser_verifier.sigma_hit_m);
}

void AppendProtocol(std::string* t, int queries, int particles, int initial, bool camera) {
  if (camera) {
    *t += "Every trial runs semloc run's semantic pipeline on the frames semloc run's simulator makes of the "
          "scenario's camera and motion sensors while the camera turns in place (one smooth turn of 0.5 rad/s on "
          "average, peak 0.94 rad/s), with the scenario's localization options. Bearing resection + PF: the "
          "pipeline's resection relocalizer (localization.resection) seeds the filter.";
  } else {
    *t += "Every trial runs semloc run's laser pipeline on the trial's scans and odometry, with the scenario's "
          "localization options.";
  }
  if (queries > 0) {
    AppendF(t, " Relo-Net + PF: the pipeline's relocalizer asks the CNN at %d scan(s) 1 s apart, and at the last the "
               "filter is seeded anew around the modes of all of them carried there by the odometry (Relocalizer).",
            queries);
  }
  *t += "\n\n";
  if (initial > particles) {
    AppendF(t, "Every filter takes its first scan after each seeding with %d particles and keeps %d of them.\n\n",
            initial, particles);
  }
}

void AppendCnnSummary(std::string* t, CnnStats* c, int threads, const MethodSettings& ms) {
  std::sort(c->inference_ms.begin(), c->inference_ms.end());
  const double median_ms = c->inference_ms.empty() ? 0 : c->inference_ms[c->inference_ms.size() / 2];
  double mp = 0, mr = 0;
  for (double v : c->position_m) mp += v / c->position_m.size();
  for (double v : c->heading_rad) mr += v / c->heading_rad.size();
  AppendF(t, "CNN alone at the trials' first scans: mean position error %.2f m, mean heading error %.3f rad, "
             "scene classified correctly %d/%d (%.1f %%; seed: 98.6 %%); inference %.2f ms median per scan "
             "(laser image + forward pass, %d thread(s); seed: 0.5 s).\n",
          mp, mr, c->scene_right, c->scene_total, 100.0 * c->scene_right / std::max(1, c->scene_total), median_ms,
          threads);
  AppendF(t, "The truth inside the seeding window (%.1f m, +-%.2f rad) of the strongest mode (of the first query in "
             "that scene): %d/%d; of some seeded mode: %d/%d (%.2f modes seeded per trial, weight >= %.2f); within the "
             "radius of some seeded mode, whatever the heading: %d/%d.\n",
          ms.radius_m, ms.half_angle_rad, c->strongest_covers, c->seeded, c->some_covers, c->seeded,
          static_cast<double>(c->modes_seeded) / std::max(1, c->seeded), ms.min_mode_weight,
          c->some_covers_position, c->seeded);
  if (ms.queries > 1) {
    AppendF(t, "The scene by all %d queries' class probabilities together: right in %d/%d.\n", ms.queries, c->seeded,
            c->scene_total);
  }
}

void AppendSceneTable(std::string* t, int scene_index, const std::vector<std::vector<int>>& success,
                      const std::vector<std::vector<double>>& converged, int sites, int trials, bool camera) {
  const char* paper[2][2] = {{"2/140", "139/140"}, {"6/160", "158/160"}};
  AppendF(t, "| Method | Success (%%, Wilson 95 %% interval) | paper (env. %s) |", scene_index == 0 ? "I" : "II");
  for (int k = 0; k < sites; ++k) AppendF(t, " %s |", SiteName(k, scene_index).c_str());
  AppendF(t, " mean time to converge (s) |\n|---|---|---|");
  for (int k = 0; k < sites; ++k) *t += "---|";
  *t += "---|\n";
  for (int m = 0; m < static_cast<int>(success.size()); ++m) {  // the methods run, in Method order
    int total = 0;
    for (int v : success[m]) total += v;
    const char* ref =
        camera || m == kAugmented || m == kOracle || scene_index > 1 ? "-" : paper[scene_index][m == kReloNet ? 1 : 0];
    const Interval rate = WilsonInterval(total, static_cast<long>(sites) * trials);
    AppendF(t, "| %s | %d/%ld (%s) | %s |", MethodName(m, camera), total, rate.n,
            FormatInterval({100 * rate.estimate, 100 * rate.lo, 100 * rate.hi, rate.n}, "%.1f").c_str(), ref);
    for (int v : success[m]) AppendF(t, " %d/%d |", v, trials);
    double mean = 0;
    for (double c : converged[m]) mean += c / converged[m].size();
    AppendF(t, converged[m].empty() ? " - |\n" : " %.1f |\n", mean);
  }
}

void AppendPairedByTrial(std::string* t, const std::vector<std::vector<bool>>& outcomes, bool camera) {
  const char* reloc = camera ? "resection + PF" : "Relo-Net + PF";
  AppendF(t, "Paired by trial against %s (the same %s): trials only %s succeeded in, trials only the method did, "
             "and McNemar's exact two-sided p:\n\n"
             "| Method | only %s | only this method | p |\n|---|---|---|---|\n",
          MethodName(kReloNet, camera), camera ? "frames" : "scans and odometry", reloc, reloc);
  for (int m = 0; m < static_cast<int>(outcomes.size()); ++m) {
    if (m == kReloNet) continue;
    long reloc_only = 0, method_only = 0;
    for (size_t i = 0; i < outcomes[m].size() && i < outcomes[kReloNet].size(); ++i) {
      reloc_only += outcomes[kReloNet][i] && !outcomes[m][i];
      method_only += outcomes[m][i] && !outcomes[kReloNet][i];
    }
    AppendF(t, "| %s | %ld | %ld | %.2g |\n", MethodName(m, camera), reloc_only, method_only,
            McNemarExactP(reloc_only, method_only));
  }
  *t += "\n";
}

void PrintAndWrite(const std::string& t, const std::string& output) {
  std::fputs(t.c_str(), stdout);
  if (!output.empty()) WriteFileAtomically(output, t);
}

const char kChannelsHeader[] =
    "| Input | Scenes | Training time (s) | Training frames | Testing frames | Mean position error (m) |"
    " Mean heading error (rad) | Scene accuracy (%, Wilson 95 % interval) |\n|---|---|---|---|---|---|---|---|\n";
const char kChannelsSeedFigures[] =
    "\nSeed (Tables IV/V, 4803/4750 training frames, hours of training): 3-channel 5.543 / 4.540 m, "
    "6-channel 1.920 / 1.87 m, 12-channel 1.900 / 1.845 m, 18-channel 1.912 / 1.834 m.\n";

}  // namespace semloc::harness
