// The text of `semloc reloc eval | replay | channels` (internal to the harness):
// markdown tables and the paper's figures beside them.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "bench/harness/reloc_trial.h"

namespace semloc::harness {

// The failed trials of a scene by what their scans (camera: bearings) say.
void AppendFailures(std::string* t, const std::vector<std::array<int, 3>>& failed, bool camera = false);
// The verifier, when the scene's scenario enables it.
void AppendVerifier(std::string* t, const Scene& sc);
// The options beyond the seed's protocol, when they are used.
// queries: the Relo-Net's; 0 when it does not run. camera: the camera scenes' protocol.
void AppendProtocol(std::string* t, int queries, int particles, int initial, bool camera = false);
void AppendCnnSummary(std::string* t, CnnStats* c, int threads, const MethodSettings& ms);
// One scene's Table II/III: success per method and site, the paper's figure, mean time.
// A camera scene has no paper figures.
void AppendSceneTable(std::string* t, int scene_index, const std::vector<std::vector<int>>& success,
                      const std::vector<std::vector<double>>& converged, int sites, int trials, bool camera = false);
// Every method against the relocalizer (Relo-Net + PF; camera: resection + PF) on the
// same trials (outcomes[method][trial]): trials only one of the two succeeded in, and
// McNemar's exact p.
void AppendPairedByTrial(std::string* t, const std::vector<std::vector<bool>>& outcomes, bool camera = false);
// The text to stdout, and to `output` (atomically) when one is named.
void PrintAndWrite(const std::string& t, const std::string& output);
// Table IV/V's header row, and the seed's figures under it.
extern const char kChannelsHeader[];
extern const char kChannelsSeedFigures[];

}  // namespace semloc::harness
