// RelocationNet: the checks and the archive's check here, the network in the module
// libsemloc_torch.so (torch_module.cc), loaded the first time one is made or read.
#include "localization/reloc/relocation_net.h"

#include <dlfcn.h>
#include <minizip/unzip.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>

#include "core/csv.h"
#include "core/error.h"
#include "core/output_files.h"
#include "localization/reloc/torch_module.h"

namespace semloc {
namespace {

constexpr int kMaxModes = 64;

// Where the module is: $SEMLOC_TORCH_MODULE when set, else lib/ beside the program's
// bin/ (the build tree's layout, and an install's).
std::string ModulePath() {
  if (const char* path = std::getenv("SEMLOC_TORCH_MODULE"); path && *path) return path;
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "libsemloc_torch.so";  // the loader's own search path
  return (exe.parent_path().parent_path() / "lib" / "libsemloc_torch.so").string();
}

const TorchModule& Torch() {
  static const TorchModule* module = [] {
    const std::string path = ModulePath();
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!handle) {
      throw std::runtime_error("cannot load semloc's libtorch module (the CNN relocalizer): " +
                               std::string(dlerror()) + " (set SEMLOC_TORCH_MODULE to its path)");
    }
    using Entry = const TorchModule* (*)();
    const auto entry = reinterpret_cast<Entry>(dlsym(handle, "semloc_torch_module"));
    const TorchModule* m = entry ? entry() : nullptr;
    if (!m || m->abi != TorchModule::kAbi) {
      throw std::runtime_error(path + ": not a libtorch module of this build of semloc");
    }
    return m;  // never closed: libtorch is not made to be unloaded
  }();
  return *module;
}

void CheckNetwork(const std::string& file, const LaserImageOptions& image, const std::vector<SceneBounds>& scenes,
                  int modes) {
  if (modes < 1 || modes > kMaxModes) throw InputError(file, 0, "modes: expected 1 to " + std::to_string(kMaxModes));
  if (std::string error; !image.IsValid(&error)) throw InputError(file, 0, error);
  if (scenes.empty()) throw InputError(file, 0, "expected at least one scene");
}

// A model file's metadata, before the module builds its network.
void CheckMetadata(const std::string& path, const RelocationBackend& m) {
  std::string why;
  if (!m.image.IsValid(&why)) throw InputError(path, 0, "model metadata: " + why);
  if (m.image.size_px < 8 || m.modes < 1 || m.modes > kMaxModes) {
    throw InputError(path, 0, "model metadata: image size under 8 px, or modes not in [1, " +
                                  std::to_string(kMaxModes) + "]");
  }
  for (const SceneBounds& sb : m.scenes) {
    if (!(std::isfinite(sb.x_min) && std::isfinite(sb.x_max) && std::isfinite(sb.y_min) && std::isfinite(sb.y_max) &&
          sb.x_min <= sb.x_max && sb.y_min <= sb.y_max)) {
      throw InputError(path, 0, "model metadata: scene '" + sb.name + "' has bounds that are not finite or not ordered");
    }
  }
}

// Every entry of a model file's zip archive read through and its CRC-32 checked (minizip),
// before libtorch parses any of it: libtorch reads the archive without checking the CRCs
// and hands damaged bytes to its TorchScript parser, which can crash on them (a SEGV in
// ScriptTypeParser::parseClassConstant, found by tests/fuzz/model_fuzz.cc). An archive
// without entries is rejected here too (libtorch leaks its reader on one).
void CheckArchive(const std::string& path) {
  unzFile zip = unzOpen64(path.c_str());
  if (!zip) throw InputError(path, 0, "truncated or damaged model file: not a zip archive");
  struct Closer {
    unzFile zip;
    ~Closer() { unzClose(zip); }
  } closer{zip};
  std::vector<char> buffer(1 << 16);
  int entries = 0;
  int at = unzGoToFirstFile(zip);
  for (; at == UNZ_OK; at = unzGoToNextFile(zip), ++entries) {
    char name[256] = "";
    unz_file_info64 info;
    if (unzGetCurrentFileInfo64(zip, &info, name, sizeof name, nullptr, 0, nullptr, 0) != UNZ_OK ||
        unzOpenCurrentFile(zip) != UNZ_OK) {
      throw InputError(path, 0, "truncated or damaged model file: entry " + std::to_string(entries + 1) +
                                    " of its archive cannot be read");
    }
    int read;
    uint64_t total = 0;
    while ((read = unzReadCurrentFile(zip, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) {
      total += static_cast<uint64_t>(read);
    }
    // UNZ_CRCERROR when the bytes read do not match the CRC -- but minizip checks the CRC
    // only when it has read the directory's uncompressed size, so a size the data does
    // not fill passes it; libtorch allocates that size (4 GB for one damaged byte, found
    // by tests/fuzz/model_fuzz.cc).
    const int closed = unzCloseCurrentFile(zip);
    if (read < 0 || closed != UNZ_OK || total != info.uncompressed_size) {
      throw InputError(path, 0, std::string("damaged model file: entry '") + name +
                                    "' of its archive does not match its CRC-32 or its size");
    }
  }
  if (at != UNZ_END_OF_LIST_OF_FILE) throw InputError(path, 0, "truncated or damaged model file: its archive's directory");
  if (entries == 0) throw InputError(path, 0, "not a semloc relocation model: an empty archive");
}

}  // namespace

bool RelocTrainOptions::IsValid(std::string* error) const {
  if (epochs < 1) return ViolatedConstraint(error, "train", "epochs >= 1");
  if (batch_size < 1) return ViolatedConstraint(error, "train", "batch_size >= 1");
  if (!(learning_rate > 0) || !std::isfinite(learning_rate)) return ViolatedConstraint(error, "train", "learning_rate > 0");
  if (!(beta >= 0) || !std::isfinite(beta)) return ViolatedConstraint(error, "train", "beta >= 0");
  if (!(gamma >= 0) || !std::isfinite(gamma)) return ViolatedConstraint(error, "train", "gamma >= 0");
  if (threads < 1) return ViolatedConstraint(error, "train", "threads >= 1");
  return true;
}

RelocationNet::RelocationNet(std::unique_ptr<RelocationBackend> impl) : impl_(std::move(impl)) {}

RelocationNet::RelocationNet(const LaserImageOptions& image, std::vector<SceneBounds> scenes, uint64_t seed,
                             int modes) {
  CheckNetwork("<relocation net>", image, scenes, modes);
  impl_ = Torch().create(image, std::move(scenes), seed, modes);
}

RelocationNet::~RelocationNet() = default;
RelocationNet::RelocationNet(RelocationNet&&) noexcept = default;
RelocationNet& RelocationNet::operator=(RelocationNet&&) noexcept = default;

const LaserImageOptions& RelocationNet::image_options() const { return impl_->image; }
const std::vector<SceneBounds>& RelocationNet::scenes() const { return impl_->scenes; }
bool RelocationNet::checksum_verified() const { return impl_->checksum_verified; }
int RelocationNet::modes() const { return impl_->modes; }
int64_t RelocationNet::parameter_count() const { return impl_->parameter_count(); }

void SetTorchThreads(int threads) { Torch().set_threads(threads); }

void RelocationNet::Save(const std::string& path) const {
  StagedFile file(path);  // the model appears whole or not at all
  try {
    impl_->Save(file.path());
  } catch (const InputError& e) {  // named by the temporary: name the model
    const std::string what = e.what(), prefix = file.path() + ": ";
    throw InputError(path, 0, what.rfind(prefix, 0) == 0 ? what.substr(prefix.size()) : what);
  } catch (const std::exception& e) {
    throw InputError(path, 0, std::string("write failed: ") + e.what());
  }
  file.Commit();
}

RelocationNet RelocationNet::Load(const std::string& path) {
  if (!PathExists(path)) throw InputError(path, 0, "no such model file");
  CheckArchive(path);
  return RelocationNet(Torch().load(path, CheckMetadata));
}

std::vector<RelocEpoch> RelocationNet::Train(std::vector<RelocSample> train,
                                             const std::vector<RelocSample>& validation,
                                             const RelocTrainOptions& options,
                                             const std::function<void(int, int, int, double)>& progress,
                                             const std::function<void(int, std::vector<RelocSample>*)>& refresh) {
  return impl_->Train(std::move(train), validation, CheckedOptions(options), progress, refresh);
}

RelocPrediction RelocationNet::Predict(const std::vector<float>& image, double rotation) const {
  const int S = impl_->image.size_px;
  if (image.size() != static_cast<size_t>(impl_->image.channels) * S * S) {
    throw InputError("<relocation net>", 0, "input image has the wrong size for this model");
  }
  return impl_->Predict(image, rotation);
}

}  // namespace semloc
