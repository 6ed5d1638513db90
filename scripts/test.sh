#!/usr/bin/env bash
# Sets up (packages + build), checks the formatting, runs every test with ctest, and runs
# every fuzz target briefly.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
scripts/setup.sh
build=${APIARY_BUILD_DIR:-build}
echo "test: clang-format check"
find common planner agent tests \( -name '*.cpp' -o -name '*.hpp' \) -print0 | xargs -0 clang-format --dry-run --Werror
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600
# Every libFuzzer target for a short bounded run (tests/fuzz/README.md; a longer run:
# scripts/fuzz.sh --runs 1000000 --seconds 1200).
echo "test: fuzzing, ${APIARY_FUZZ_SECONDS:-10} s per target"
scripts/fuzz.sh --seconds "${APIARY_FUZZ_SECONDS:-10}"
