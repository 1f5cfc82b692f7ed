#!/bin/sh
# The long version of the kill -9 crash test of `memsnav record` (docs/record.md): the test suite runs
# RecordCrash.KillNineAtRandomMomentsLosesNothingCommitted with 20 trials; this runs TRIALS of them
# (default 500) with SEED (default: the current time, printed so a failure can be repeated).
# Usage: scripts/soak-record.sh [TRIALS] [SEED] [BUILD_DIR]   (BUILD_DIR default build/release)
set -eu
trials=${1:-500}
seed=${2:-$(date +%s)}
build=${3:-build/release}
exe="$build/tests/memsnav_tests_app"
[ -x "$exe" ] || { echo "soak-record: $exe not built (cmake --build $build --target memsnav_tests_app memsnav_cli)" >&2; exit 2; }
echo "soak-record: $trials trials, seed $seed"
start=$(date +%s)
MEMSNAV_CRASH_TRIALS=$trials MEMSNAV_CRASH_SEED=$seed "$exe" --gtest_brief=1 \
  --gtest_filter='RecordCrash.KillNineAtRandomMomentsLosesNothingCommitted'
echo "soak-record: $trials trials passed in $(( $(date +%s) - start )) s (seed $seed)"
