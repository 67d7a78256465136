#!/bin/bash
# docs/scale-out.md's "GNU parallel, one machine" recipe, run as written on a small sweep
# (4 cells of a 5 s classroom): 2 shards at once under GNU parallel, then merged. The
# merged results must be byte for byte those of one `semloc sweep` on one machine.
#   tests/scaleout/gnu_parallel.sh SEMLOC_BINARY SOURCE_DIR WORK_DIR
set -euo pipefail
semloc=$1 src=$2 work=$3
rm -rf "$work" && mkdir -p "$work"
cat > "$work/small.yaml" <<YAML
name: small
scenarios: [$src/scenarios/classroom.yaml]
seeds: 2
set: {duration: 5, localization.filter.particles: 300}
grid:
  localization.feature_points: [true, false]
YAML
cd "$work"
# The recipe (docs/scale-out.md), with 2 shards for 2 cores.
parallel -j 2 "$semloc" sweep small.yaml -o out/shard{} --shard {}/2 -j 1 -q ::: 0 1
"$semloc" sweep merge out/shard0 out/shard1 -o out/merged -q
# One machine, one command.
"$semloc" sweep small.yaml -o out/single -j 2 -q
for f in results.csv summary.csv summary.md summary.json sweep.json; do
  cmp "out/merged/$f" "out/single/$f" || { echo "gnu_parallel.sh: $f differs between the merged shards and one run"; exit 1; }
done
test "$(ls out/merged/cells | wc -l)" -eq 4
echo "gnu_parallel.sh: 2 shards under GNU parallel, merged: the same bytes as one sweep"
