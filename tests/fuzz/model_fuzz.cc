// The relocation model loader (`--model FILE.pt`): a damaged, truncated or foreign file
// must be an InputError, never a crash or a huge allocation; a model that loads is
// queried once. Two kinds of input, chosen by the first byte:
//  - even: the rest is the whole file (foreign files, small archives);
//  - odd: the rest damages a valid model (3 channels, 8 px, saved at start-up): a 4-byte
//    little-endian length the file is cut to (0: not cut), then 5-byte patches -- a
//    4-byte offset (counted from the end when its top bit is set) and the byte written
//    there. The model is 4.7 MB (the seed's convolution widths do not shrink with the
//    image), far beyond what libFuzzer mutates well as raw bytes.
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/error.h"
#include "fuzz_util.h"
#include "localization/reloc/relocation_net.h"

namespace {

const std::string& BaseModel() {
  static const std::string bytes = [] {
    const auto path = semloc::fuzz::ScratchDir() / "base.pt";
    semloc::LaserImageOptions o;
    o.channels = 3, o.size_px = 8, o.m_per_px = 0.5;
    semloc::RelocationNet(o, {{"room", 0, 10, 0, 6}}, 1, 3).Save(path.string());
    std::ifstream f(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), {});
  }();
  return bytes;
}

uint32_t Le32(const uint8_t* p) { return p[0] | p[1] << 8 | p[2] << 16 | static_cast<uint32_t>(p[3]) << 24; }

}  // namespace

// The base model (and with it libtorch's module) is made before the first input: its 4 s
// under ASan are not an input's (a starved fuzzer timed them out as one).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  BaseModel();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const auto file = semloc::fuzz::ScratchDir() / "model.pt";
  if (data[0] % 2 == 0) {
    semloc::fuzz::WriteFile(file, std::string_view(reinterpret_cast<const char*>(data + 1), size - 1));
  } else {
    // The patches go into one long-lived copy of the model and are undone after the write:
    // a fresh 4.7 MB copy per input cost more than the rest of a rejected input.
    static std::string model = BaseModel();
    const std::string& base = BaseModel();
    size_t length = model.size();
    size_t k = 1;
    if (size >= k + 4) {
      const uint32_t cut = Le32(data + k);
      if (cut != 0) length = cut % model.size();
      k += 4;
    }
    std::vector<size_t> patched;
    for (; k + 5 <= size && length != 0; k += 5) {
      const uint32_t at = Le32(data + k);
      const size_t offset = (at & 0x7fffffffu) % length;
      patched.push_back(at & 0x80000000u ? length - 1 - offset : offset);
      model[patched.back()] = static_cast<char>(data[k + 4]);
    }
    semloc::fuzz::WriteFile(file, std::string_view(model).substr(0, length));
    for (const size_t at : patched) model[at] = base[at];
  }
  try {
    const semloc::RelocationNet net = semloc::RelocationNet::Load(file.string());
    const auto& o = net.image_options();
    net.Predict(std::vector<float>(static_cast<size_t>(o.channels) * o.size_px * o.size_px, 0.5f));
  } catch (const semloc::InputError&) {
  }
  return 0;
}
