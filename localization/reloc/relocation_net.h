// Relocation-Net (the seed's Table I): five convolutions (kernels 7, 5, 5, 3, 3, stride
// 2, SAME padding, 64-128-192-128-64 channels), each followed by leaky ReLU and a 3x3
// stride-1 max pooling (so a 64 px input still has 2 x 2 cells after conv5), then four
// fully connected layers regressing (x, y, cos theta, sin theta) -- theta as a unit
// vector avoids the wrap -- and a second head classifying the scene (the seed's
// multi-scene training). Positions are regressed normalised by each scene's extent.
// Loss: position error + beta * orientation error (+ gamma * scene cross-entropy).
//
// Not in the seed: with modes = K > 1 the pose head answers K weighted modes
// (multiple-hypothesis prediction, Rupprecht et al., ICCV 2017). A least-squares
// regressor answers an ambiguous scan (look-alike rooms) with the mean of the places it
// could be, which is none of them. Here each mode's error is the seed's loss; the mode
// nearest the truth takes 95 % of the loss and the others share 5 % (relaxed
// winner-takes-all, so no mode is left behind), and K logits learn by cross-entropy
// (weight gamma) which mode wins. The particle filter is then seeded around every mode
// of some weight, particles in proportion to the weights (SeedingModes,
// LaserMcl::InitializeAround). K = 1 is exactly the seed's regressor.
//
// libtorch stays behind this header (pimpl): nothing outside localization/reloc/
// includes torch, and no program links it -- the network lives in the module
// libsemloc_torch.so, loaded the first time a RelocationNet is made or read
// (torch_module.h; SEMLOC_TORCH_MODULE names another path to it). Saved with torch's own serialization (an archive holding the
// parameters and the metadata needed to rebuild the network).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "localization/laser/relocalizer.h"
#include "localization/reloc/laser_image.h"

namespace semloc {

struct SceneBounds {
  std::string name;
  double x_min = 0, x_max = 1, y_min = 0, y_max = 1;
};

struct RelocSample {
  std::vector<float> image;  // LaserImage() of the scans ending at the pose
  float x = 0, y = 0;
  float theta = 0;    // heading of the image's frame: the robot's, plus phi when canonical
  float heading = 0;  // the robot's heading
  int scene = 0;
};

// RelocPrediction, SeedingModes and FusedScene: localization/laser/relocalizer.h.

struct RelocTrainOptions {
  int epochs = 10;
  int batch_size = 32;
  double learning_rate = 1e-3;
  double beta = 1.0;   // weight of the orientation error
  double gamma = 0.1;  // weight of the scene cross-entropy (and, K > 1, of the winning mode's)
  int threads = 2;
  uint64_t seed = 1;

  bool IsValid(std::string* error) const;  // Ceres' pattern (core/error.h)
};

struct RelocEpoch {
  int epoch = 0;
  double train_loss = 0, validation_loss = 0;
  double validation_position_error_m = 0;  // mean over the validation samples (strongest mode)
  double seconds = 0;
};

class RelocationBackend;  // localization/reloc/torch_module.h

class RelocationNet {
 public:
  // modes: 1 = the seed's regressor, K > 1 = a mixture density head of K modes.
  RelocationNet(const LaserImageOptions& image, std::vector<SceneBounds> scenes, uint64_t seed = 1, int modes = 1);
  ~RelocationNet();
  RelocationNet(RelocationNet&&) noexcept;
  RelocationNet& operator=(RelocationNet&&) noexcept;

  // Throws InputError for a missing, truncated, foreign or damaged file (parameters that
  // do not match the file's checksum, or are not finite).
  static RelocationNet Load(const std::string& path);
  // Written via a temporary name.
  void Save(const std::string& path) const;

  // Adam on shuffled mini-batches; after each epoch reports the losses (progress gets
  // (epoch, batch, batches, running loss) after every batch). refresh, when given, may
  // replace training samples between epochs (it gets the epoch just finished).
  std::vector<RelocEpoch> Train(std::vector<RelocSample> train, const std::vector<RelocSample>& validation,
                                const RelocTrainOptions& options,
                                const std::function<void(int, int, int, double)>& progress = {},
                                const std::function<void(int, std::vector<RelocSample>*)>& refresh = {});

  // rotation: the phi LaserImage() turned a canonical image by; the returned theta is
  // the robot's heading. Safe to call from several threads at once (not during Train).
  RelocPrediction Predict(const std::vector<float>& image, double rotation = 0) const;

  const LaserImageOptions& image_options() const;
  const std::vector<SceneBounds>& scenes() const;
  int modes() const;
  int64_t parameter_count() const;
  // Loaded from a file whose parameters matched their checksum (false for a model built
  // in memory, or a file written before models carried one).
  bool checksum_verified() const;

 private:
  std::unique_ptr<RelocationBackend> impl_;
  explicit RelocationNet(std::unique_ptr<RelocationBackend> impl);
};

// Sets libtorch's intra-op threads (it starts with one).
void SetTorchThreads(int threads);

}  // namespace semloc
