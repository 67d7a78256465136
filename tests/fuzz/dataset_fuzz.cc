// The dataset reader on a directory whose files are the input's NUL-separated parts:
// meta.json, map.json, frames.csv, imu.csv, odometry.csv, laser.csv, groundtruth.tum and
// (the rest, NULs and all) sensors.bin, which a meta.json with "storage": "binary" reads;
// read tolerant and strict, replayed frame by frame.
#include "core/dataset.h"
#include "core/error.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* kFiles[] = {"meta.json", "map.json",        "frames.csv", "imu.csv", "odometry.csv",
                                 "laser.csv", "groundtruth.tum", "sensors.bin"};
  const auto parts = semloc::fuzz::Split(data, size, 8);
  const auto dir = semloc::fuzz::ScratchDir() / "dataset";
  std::filesystem::create_directories(dir);
  for (size_t k = 0; k < 8; ++k) semloc::fuzz::WriteFile(dir / kFiles[k], parts[k]);
  for (const bool strict : {false, true}) {
    try {
      semloc::DatasetReader reader(dir.string(), {.strict = strict});
      semloc::SensorFrame frame;
      while (reader.Next(&frame)) {
      }
      semloc::ReadGroundTruth(dir.string());
    } catch (const semloc::InputError&) {
    }
  }
  return 0;
}
