// The seam between RelocationNet (relocation_net.cc, linked into every program) and
// libtorch (torch_module.cc, built as the loadable module libsemloc_torch.so). libtorch
// registers some thousands of operators when it is loaded -- 0.45 s of start-up on the
// 2-core development machine, more than a whole classroom run is allowed
// (docs/performance.md, "Start-up") -- and only the relocation commands and the CNN
// relocalizer use it. So no program links libtorch: RelocationNet loads the module with
// dlopen the first time a network is made or read, and everything else starts without it.
//
// Private to localization/reloc/. What is not torch stays on this side of the seam: the
// options' checks, a model file's archive check (minizip) and the check of its metadata,
// so the module does nothing but build, train, save, read and run the network.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "localization/reloc/relocation_net.h"

namespace semloc {

// One network, its metadata beside it (RelocationNet's accessors read these).
class RelocationBackend {
 public:
  virtual ~RelocationBackend() = default;
  virtual void Save(const std::string& path) const = 0;
  // options are checked (RelocationNet::Train).
  virtual std::vector<RelocEpoch> Train(std::vector<RelocSample> train, const std::vector<RelocSample>& validation,
                                        const RelocTrainOptions& options,
                                        const std::function<void(int, int, int, double)>& progress,
                                        const std::function<void(int, std::vector<RelocSample>*)>& refresh) = 0;
  // image has the model's size (RelocationNet::Predict checks it).
  virtual RelocPrediction Predict(const std::vector<float>& image, double rotation) const = 0;
  virtual int64_t parameter_count() const = 0;

  LaserImageOptions image;
  std::vector<SceneBounds> scenes;
  int modes = 1;
  bool checksum_verified = false;
};

// What the module's one exported function, semloc_torch_module(), returns.
struct TorchModule {
  // Changes whenever this struct or RelocationBackend does: a module of another build
  // is refused rather than called.
  static constexpr int kAbi = 1;
  int abi = 0;
  // A network of random weights drawn from seed, for metadata already checked.
  std::unique_ptr<RelocationBackend> (*create)(const LaserImageOptions& image, std::vector<SceneBounds> scenes,
                                               uint64_t seed, int modes) = nullptr;
  // Reads a model file whose archive has been checked. check gets the metadata (image,
  // scenes, modes) before the network is built and throws InputError when it is not
  // acceptable; any other failure is an InputError naming path too.
  std::unique_ptr<RelocationBackend> (*load)(const std::string& path,
                                             void (*check)(const std::string& path, const RelocationBackend& metadata)) =
      nullptr;
  void (*set_threads)(int threads) = nullptr;
};

}  // namespace semloc

extern "C" const semloc::TorchModule* semloc_torch_module();
