#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include "bench/harness/plot.h"
#include "bench/harness/progress.h"
#include "core/interrupt.h"
#include "bench/harness/statistics.h"
#include "core/csv.h"
#include "core/output_files.h"
#include "bench/harness/reloc.h"
#include "bench/harness/reloc_scene.h"
#include "bench/harness/reloc_table.h"
#include "core/angles.h"
#include "core/error.h"
#include "core/rng.h"
#include "localization/reloc/laser_image.h"
#include "localization/reloc/relocation_net.h"
#include "sim/relocation_data.h"
#include "sim/sensors/laser_model.h"

namespace semloc::harness {
namespace {

// Training samples: sim's approach sequences (SampleApproach) turned into CNN inputs.
std::vector<RelocSample> MakeSamples(const Scene& s, int scene_index, int count, const LaserImageOptions& image,
                                     uint64_t seed, const std::string& stream) {
  Rng rng(seed, "reloc." + stream + "." + s.scenario.name);
  sim::LaserModel laser(s.scenario.sensors.laser, rng.Bits());
  const int scans = ScansForChannels(image.channels);
  std::vector<RelocSample> out;
  out.reserve(count);
  while (static_cast<int>(out.size()) < count) {
    ThrowIfInterrupted();
    const std::optional<sim::ScanSequence> q =
        sim::SampleApproach(*s.free, *s.world, &laser, s.scenario.sensors.laser.rate_hz, scans, &rng);
    if (!q) continue;
    std::vector<const LaserScan*> ptr(scans);
    for (int k = 0; k < scans; ++k) ptr[k] = &q->scans[k];
    const Eigen::Vector3d& pose = q->truth.back();
    RelocSample sample;
    double rotation = 0;
    sample.image = LaserImage(ptr, image, &rotation);
    sample.x = static_cast<float>(pose.x());
    sample.y = static_cast<float>(pose.y());
    sample.theta = static_cast<float>(WrapAngle(pose.z() + rotation));
    sample.heading = static_cast<float>(pose.z());
    sample.scene = scene_index;
    out.push_back(std::move(sample));
  }
  return out;
}

struct Trained {
  RelocationNet net;
  std::vector<RelocEpoch> history;
  double seconds = 0;
};

Trained TrainOn(const std::vector<std::unique_ptr<Scene>>& scenes, const LaserImageOptions& image, int samples,
                const RelocTrainOptions& options, bool quiet, double refresh = 0, int modes = 1) {
  std::vector<RelocSample> train, validation;
  std::vector<SceneBounds> bounds;
  const auto start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < scenes.size(); ++i) {
    auto t = MakeSamples(*scenes[i], static_cast<int>(i), samples, image, options.seed, "train");
    auto v = MakeSamples(*scenes[i], static_cast<int>(i), std::max(50, samples / 10), image, options.seed, "validation");
    train.insert(train.end(), std::make_move_iterator(t.begin()), std::make_move_iterator(t.end()));
    validation.insert(validation.end(), std::make_move_iterator(v.begin()), std::make_move_iterator(v.end()));
    bounds.push_back(scenes[i]->bounds);
  }
  if (!quiet) {
    std::fprintf(stderr, "  %zu training and %zu validation samples simulated in %.1f s\n", train.size(),
                 validation.size(), Seconds(start));
  }
  Trained r{RelocationNet(image, bounds, options.seed, modes), {}, 0};
  const auto t0 = std::chrono::steady_clock::now();
  // Refresh: after epoch e, the samples of slot (e - 1) mod (1 / refresh) of every scene
  // are replaced by new ones from their own stream, so the set keeps its size and order.
  const int fresh = static_cast<int>(std::lround(refresh * samples));
  auto renew = [&](int epoch, std::vector<RelocSample>* set) {
    const int slots = std::max(1, samples / std::max(1, fresh));
    const int slot = (epoch - 1) % slots;
    for (size_t i = 0; i < scenes.size(); ++i) {
      auto f = MakeSamples(*scenes[i], static_cast<int>(i), fresh, image, options.seed,
                           "train.epoch" + std::to_string(epoch));
      for (int k = 0; k < fresh; ++k) (*set)[i * samples + static_cast<size_t>(slot) * fresh + k] = std::move(f[k]);
    }
  };
  std::optional<Progress> progress;
  int batches_done = 0;
  r.history = r.net.Train(
      std::move(train), validation, options,
      [&](int epoch, int batch, int batches, double loss) {
        ThrowIfInterrupted();  // after a batch: the model file is not written
        if (!progress) progress.emplace("semloc reloc train", static_cast<long>(batches) * options.epochs, "batches", quiet);
        char note[48];
        std::snprintf(note, sizeof note, "epoch %d/%d, loss %.4f", epoch, options.epochs, loss);
        progress->SetNote(note);
        const int now = (epoch - 1) * batches + batch;  // the callback's epoch and batch are 1-based
        progress->Advance(now - batches_done);
        batches_done = now;
      },
      fresh > 0 ? std::function<void(int, std::vector<RelocSample>*)>(renew)
                : std::function<void(int, std::vector<RelocSample>*)>());
  r.seconds = Seconds(t0);
  return r;
}

}  // namespace

int RunRelocTrain(const RelocTrainArgs& a) {
  if (!ValidLaserImageChannels(a.channels)) throw InputError("<command line>", 0, "--channels: expected 3, 6, 12 or 18");
  if (a.epochs < 1 || a.samples_per_scene < 1 || a.batch_size < 1) {
    throw InputError("<command line>", 0, "--epochs, --samples and --batch: expected >= 1");
  }
  const LaserImageOptions image{a.channels, a.size_px, a.m_per_px, a.canonical};
  if (std::string error; !image.IsValid(&error)) {
    const char* option = error.find("size_px") != std::string::npos ? "--size" : "--m-per-px";
    throw InputError("<command line>", 0, std::string(option) + ": " + error);
  }
  const auto scenes = LoadScenes(a.scenarios, a.overrides);
  RelocTrainOptions options;
  options.epochs = a.epochs;
  options.batch_size = a.batch_size;
  options.learning_rate = a.learning_rate;
  options.beta = a.beta;
  options.threads = a.threads;
  options.seed = a.seed;
  if (a.refresh < 0 || a.refresh > 1) throw InputError("<command line>", 0, "--refresh: expected a share in [0, 1]");
  Trained t = TrainOn(scenes, image, a.samples_per_scene, options, a.quiet, a.refresh, a.modes);
  t.net.Save(a.output);
  std::string csv = "epoch,train_loss,validation_loss,validation_position_error_m,seconds\n";
  Series train_curve{"training loss", {}, {}, PaletteColour(1), {}, {}};
  Series val_curve{"validation loss", {}, {}, PaletteColour(0), {}, {}};
  for (const RelocEpoch& e : t.history) {
    AppendF(&csv, "%d,%.6f,%.6f,%.4f,%.2f\n", e.epoch, e.train_loss, e.validation_loss,
            e.validation_position_error_m, e.seconds);
    train_curve.x.push_back(e.epoch), train_curve.y.push_back(e.train_loss);
    val_curve.x.push_back(e.epoch), val_curve.y.push_back(e.validation_loss);
  }
  WriteFileAtomically(a.output + ".loss.csv", csv);
  WriteLinePlotPng(a.output + ".loss.png", {train_curve, val_curve}, "Relocation-Net training",
                   {"epoch", "loss", true, true, false});
  if (!a.quiet) {
    const RelocEpoch& last = t.history.back();
    std::printf("semloc reloc train: %zu scene(s), %d channels%s, %d mode(s), %lld parameters, %d epochs in %.1f s "
                "(%d threads)\n",
                scenes.size(), a.channels, a.canonical ? " (canonical frame)" : "", t.net.modes(),
                static_cast<long long>(t.net.parameter_count()), a.epochs, t.seconds, a.threads);
    std::printf("  final training loss %.4f, validation loss %.4f, validation position error %.3f m\n",
                last.train_loss, last.validation_loss, last.validation_position_error_m);
    std::printf("  wrote %s, %s.loss.csv, %s.loss.png\n", a.output.c_str(), a.output.c_str(), a.output.c_str());
  }
  return 0;
}

int RunRelocChannels(const RelocChannelsArgs& a) {
  const auto scenes = LoadScenes(a.scenarios, a.overrides);
  std::string t;
  AppendF(&t, "CNN input channels (Table IV/V analog): %d training and %d test samples per scene, %d epochs, "
              "%d threads; error of the CNN alone on the test set.\n\n",
          a.samples_per_scene, a.test_samples_per_scene, a.epochs, a.threads);
  t += kChannelsHeader;
  Progress progress("semloc reloc channels", static_cast<long>(a.channels.size()), "models");
  for (int channels : a.channels) {
    if (!ValidLaserImageChannels(channels)) throw InputError("<command line>", 0, "--channels: 3, 6, 12 or 18");
    const LaserImageOptions image{channels, 32, 0.5, a.canonical};  // the reloc train defaults
    RelocTrainOptions options;
    options.beta = 0.1;
    options.epochs = a.epochs;
    options.threads = a.threads;
    options.seed = a.seed;
    const auto start = std::chrono::steady_clock::now();
    Trained tr = TrainOn(scenes, image, a.samples_per_scene, options, true);
    const double train_s = Seconds(start);
    double pos = 0, rot = 0;
    int right = 0, n = 0;
    for (size_t i = 0; i < scenes.size(); ++i) {
      for (const RelocSample& s : MakeSamples(*scenes[i], static_cast<int>(i), a.test_samples_per_scene, image,
                                              a.seed, "test")) {
        const RelocPrediction p = tr.net.Predict(s.image, WrapAngle(s.theta - s.heading));
        pos += std::hypot(p.x - s.x, p.y - s.y);
        rot += std::abs(AngleDiff(p.theta, s.heading));
        right += p.scene == s.scene;
        ++n;
      }
    }
    const Interval accuracy = WilsonInterval(right, n);
    AppendF(&t, "| %d-channel | %zu | %.0f | %zu | %d | %.3f | %.3f | %s |\n", channels, scenes.size(), train_s,
            scenes.size() * a.samples_per_scene, n, pos / n, rot / n,
            FormatInterval({100 * accuracy.estimate, 100 * accuracy.lo, 100 * accuracy.hi, n}, "%.1f").c_str());
    std::fprintf(stderr, "  %d channels: %.0f s, mean position error %.3f m\n", channels, train_s, pos / n);
    progress.Advance();
  }
  t += kChannelsSeedFigures;
  PrintAndWrite(t, a.output);
  return 0;
}

}  // namespace semloc::harness
