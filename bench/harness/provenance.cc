#include "bench/harness/provenance.h"

namespace semloc::harness {

extern const char* const kBuildCommit;  // build/generated/build_commit.cc (cmake/provenance.cmake)

const Provenance& BuildProvenance() {
  static const Provenance p{SEMLOC_VERSION, kBuildCommit, SEMLOC_BUILD_TYPE};
  return p;
}

nlohmann::json ProvenanceJson() {
  const Provenance& p = BuildProvenance();
  return {{"version", p.version}, {"commit", p.commit}, {"build_type", p.build_type}};
}

}  // namespace semloc::harness
