// map_server maps: the input's NUL-separated parts are map.yaml and map.pgm (a YAML
// naming `image: map.pgm` reads the second part).
#include "core/error.h"
#include "core/map_io.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto parts = semloc::fuzz::Split(data, size, 2);
  const auto dir = semloc::fuzz::ScratchDir();
  semloc::fuzz::WriteFile(dir / "map.yaml", parts[0]);
  semloc::fuzz::WriteFile(dir / "map.pgm", parts[1]);
  try {
    semloc::LoadMapServerMap((dir / "map.yaml").string());
  } catch (const semloc::InputError&) {
  }
  return 0;
}
