// `semloc sweep SWEEP.yaml -o DIR` and `semloc sweep merge`: ablation sweeps over
// options x scenarios x seeds (docs/scale-out.md). Every cell is one `semloc run` whose
// outputs stay in DIR/cells/NNNN/; results.csv has a row per cell, summary.md / .csv the
// mean and 95 % confidence interval per configuration, and each `plots:` entry a PNG.
// Finished cells are skipped (resume); `--shard I/N` runs the cells with
// index % N == I, and `merge` joins shard directories into one that is byte for byte
// what a single run writes.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace semloc::harness {

struct SweepArgs {
  std::string sweep;   // SWEEP.yaml
  std::string output;  // DIR
  int jobs = 0;        // cells run at once; 0: the machine's cores
  int shard_index = 0, shard_count = 1;
  bool list = false;  // validate and print the cells, run nothing
  bool quiet = false;
};
int RunSweep(const SweepArgs& args);

// Loads and validates SWEEP.yaml and every cell's scenario as `sweep --list` does;
// returns the number of cells. Throws InputError.
size_t CheckSweep(const std::string& path);

// Parses "I/N" (0 <= I < N) into args; throws InputError.
void ParseShard(const std::string& text, SweepArgs* args);

struct SweepMergeArgs {
  std::vector<std::string> shards;  // shard output directories
  std::string output;
  bool quiet = false;
};
int RunSweepMerge(const SweepMergeArgs& args);

}  // namespace semloc::harness
