#!/bin/bash
# Builds the unit-test executables with clang under ASan + UBSan + LSan (in the fuzz
# targets' build, scripts/lib/clang-sanitize.sh, so CI compiles the libraries once for
# both) and runs them. Any report -- a memory error, undefined behaviour, a leak -- fails
# the run. Leaks proven to be in third-party code are suppressed in
# tests/sanitize/lsan.supp, each with its reason.
#   scripts/sanitize.sh [SUITE ...]    (default: core sim localization)
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${SEMLOC_FUZZ_BUILD:-$root/build-fuzz}
suites=("$@")
[ ${#suites[@]} -eq 0 ] && suites=(core sim localization)
source "$root/scripts/lib/clang-sanitize.sh"
sanitize_configure "$root" "$build"
targets=()
for s in "${suites[@]}"; do targets+=("semloc_${s}_tests"); done
cmake --build "$build" -j"$(nproc 2>/dev/null || echo 2)" --target "${targets[@]}" > "$build/sanitize-build.log" 2>&1 ||
  { tail -n 40 "$build/sanitize-build.log"; exit 1; }
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
export LSAN_OPTIONS=suppressions=$root/tests/sanitize/lsan.supp:print_suppressions=0
status=0
for t in "${targets[@]}"; do
  start=$(date +%s)
  if "$build/bin/$t" --gtest_brief=1 > "$build/$t.log" 2>&1; then
    echo "$t: passed under ASan + UBSan + LSan in $(( $(date +%s) - start )) s"
  else
    status=1
    echo "$t: FAILED (log: $build/$t.log)"
    grep -E "ERROR: |runtime error|SUMMARY|FAILED|Failure" "$build/$t.log" | head -n 20 || true
  fi
done
exit $status
