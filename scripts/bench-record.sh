#!/bin/bash
# A performance record: the headline micro-benchmarks and whole runs of the current tree
# and of a baseline commit, built side by side and measured alternately in one run (the
# machines are noisy; only ratios measured together are compared). Writes
# bench/records/COMMIT.json (the machine's description, every median, new / baseline
# ratios) and flags any figure more than 10 % slower than the baseline.
#   scripts/bench-record.sh [--baseline REV] [--repetitions N] [-o FILE] [--markdown DOC]
# --markdown DOC writes the table between DOC's <!-- record --> and <!-- /record --> lines
# (docs/performance.md's "The performance record").
# REV defaults to the commit of the newest record in bench/records/, else HEAD~1. Exit 0,
# or 3 when a figure regressed. Needs a built tree (scripts/bootstrap.sh).
set -euo pipefail
exec python3 "$(dirname "$0")/bench_record.py" "$@"
