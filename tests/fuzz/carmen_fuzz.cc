// The CARMEN log reader on arbitrary text.
#include "core/carmen_log.h"
#include "core/error.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = semloc::fuzz::ScratchDir() / "fuzz.log";
  semloc::fuzz::WriteFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    semloc::ReadCarmenLog(path.string());
  } catch (const semloc::InputError&) {
  }
  return 0;
}
