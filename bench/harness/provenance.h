// What made an output: semloc's version, the commit it was built from and the build
// type, and the schema version of the files it writes (docs/metrics.md). Recorded in
// metrics.json, a sweep's summary.json and results.csv, and the HTML report.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace semloc::harness {

// Raised when a field of metrics.json or summary.json changes its meaning or goes away
// (fields added keep it).
inline constexpr int kSchemaVersion = 1;

struct Provenance {
  std::string version;     // semloc's (CMake project version)
  std::string commit;      // git rev-parse HEAD at the build, "-dirty" with local changes; "unknown" outside git
  std::string build_type;  // CMAKE_BUILD_TYPE
};
const Provenance& BuildProvenance();

// {"version": ..., "commit": ..., "build_type": ...}
nlohmann::json ProvenanceJson();

}  // namespace semloc::harness
