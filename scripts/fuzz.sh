#!/bin/bash
# Runs one libFuzzer target of tests/fuzz for SECONDS (default 60) under ASan + UBSan:
# configures and builds build-fuzz/ with clang (only the target and the libraries it
# links), replays every saved regression input of the target
# (tests/fuzz/regressions/TARGET/), then fuzzes from the shipped seed corpus
# (tests/fuzz/corpus/TARGET/) into a working corpus in build-fuzz/corpus/TARGET/.
# Limits per input: 10 s, 2 GB RSS, 2 GB per allocation. A finding is written to
# build-fuzz/artifacts/ and the script exits non-zero.
#   scripts/fuzz.sh {scenario|dataset|carmen|map|sweep|bench_json|model} [SECONDS [RUNS [SEED]]]
# RUNS stops after that many executions (the 10^6-execution runs of docs/architecture.md).
# SEED, as ctest gives: libFuzzer's -seed, and a fresh working corpus
# (build-fuzz/corpus-seeded/TARGET/) grown from the shipped seeds only, so that runs of a
# commit explore about the same inputs (when RUNS, not SECONDS, ends them; coverage
# feedback still varies a little with the libraries' threads and allocations).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
usage="usage: scripts/fuzz.sh scenario|dataset|carmen|map|sweep|bench_json|model [SECONDS [RUNS [SEED]]]"
target=${1:?$usage}
seconds=${2:-60}
runs=${3:--1}
seed=${4:-}
build=${SEMLOC_FUZZ_BUILD:-$root/build-fuzz}
case "$target" in scenario|dataset|carmen|map|sweep|bench_json|model) ;; *) echo "scripts/fuzz.sh: unknown target '$target'" >&2; exit 2;; esac
source "$root/scripts/lib/clang-sanitize.sh"
sanitize_configure "$root" "$build"
cmake --build "$build" -j"$(nproc 2>/dev/null || echo 2)" --target "semloc_fuzz_$target" > /dev/null
bin="$build/bin/semloc_fuzz_$target"
# The targets write their inputs as files into a scratch directory: in memory where it can be.
if [ -z "${TMPDIR:-}" ] && [ -d /dev/shm ] && [ -w /dev/shm ]; then export TMPDIR=/dev/shm; fi
export LSAN_OPTIONS=suppressions=$root/tests/sanitize/lsan.supp:print_suppressions=0
limits=(-rss_limit_mb=2048 -malloc_limit_mb=2048 -timeout=10)
regressions="$root/tests/fuzz/regressions/$target"
if compgen -G "$regressions/*" > /dev/null; then
  "$bin" "${limits[@]}" "$regressions"/* 2>&1 | tail -n 2
fi
corpus="$build/corpus/$target"
seeding=()
if [ -n "$seed" ]; then
  corpus="$build/corpus-seeded/$target"
  rm -rf "$corpus"
  seeding=(-seed="$seed")
fi
mkdir -p "$corpus" "$build/artifacts"
log="$build/$target.log"
status=0
"$bin" "${limits[@]}" "${seeding[@]}" -max_len=65536 -max_total_time="$seconds" -runs="$runs" -print_final_stats=1 \
  -artifact_prefix="$build/artifacts/$target-" "$corpus" "$root/tests/fuzz/corpus/$target" > "$log" 2>&1 ||
  status=$?
grep -E "^(stat::number_of_executed_units|stat::peak_rss_mb|Done |==[0-9]+==ERROR|SUMMARY|Test unit written|artifact_prefix)" "$log" || true
if [ "$status" -ne 0 ]; then
  echo "scripts/fuzz.sh: $target: a finding (exit $status); the log is $log" >&2
  exit 1
fi
