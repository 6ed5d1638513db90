#!/usr/bin/env bash
# Sets up (packages + build), checks the formatting, and runs every test with ctest.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
scripts/setup.sh
build=${APIARY_BUILD_DIR:-build}
echo "test: clang-format check"
find common planner agent tests \( -name '*.cpp' -o -name '*.hpp' \) -print0 | xargs -0 clang-format --dry-run --Werror
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600
