#!/usr/bin/env bash
# The main job: sets up (packages + build), then runs the multi-process demo on loopback:
# 5 agents, 2 workers and the planner plan and fly the paper's V5 (apiary-demo).
# Exits 0 only if the agents saw no breach. Extra arguments go to apiary-demo, e.g.
#   scripts/demo.sh --planner-arg=--cycles=100 --workers 3
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"
scripts/setup.sh
build=${APIARY_BUILD_DIR:-build}
mkdir -p out
"$build/bin/apiary-demo" --scenario config/scenarios/paper_v5.yaml --output out/demo_plan.json "$@"
