#!/usr/bin/env bash
# The main job: sets up (packages + build), then plans the paper's 5-UAV V formation with
# the modified ABC at the paper's budget and writes out/paper_v5_plan.json.
# Extra arguments go to `apiary plan` (e.g. --cycles 100, --optimizer pso).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
scripts/setup.sh
build=${APIARY_BUILD_DIR:-build}
mkdir -p out
"$build/bin/apiary" plan --scenario config/scenarios/paper_v5.yaml --seed 1 \
  --output out/paper_v5_plan.json "$@"
