#!/usr/bin/env bash
# The main job: sets up, then plans the paper's 5-UAV V formation with the default optimizer.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
scripts/setup.sh
build=${APIARY_BUILD_DIR:-build}
mkdir -p out
"$build/bin/apiary" plan --scenario config/scenarios/paper_v5.yaml --seed 1 --output out/paper_v5_plan.json "$@"
