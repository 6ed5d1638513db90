#!/usr/bin/env bash
# The closed-loop measurement of docs/results.md: the V5 demo, open loop and closed loop, for
# the disturbance levels none / moderate / strong (docs/closed-loop.md), over SEEDS seeds.
# Every run is a full multi-process demo on loopback; the figures are the simulation's ground
# truth (the agents' truth logs): the worst and median UAV terminal formation error, the true
# pair distances (a breach is one outside [d_safe, d_comm]), the revisions and their time.
#
#   scripts/closed-loop-results.sh [--seeds N] [--levels "none moderate strong"] [--jobs J]
#                                  [--out DIR] [--build DIR]
# Prints a markdown table; every run's log stays in DIR (default out/closed-loop).
set -euo pipefail
src=$(cd "$(dirname "$0")/.." && pwd)
seeds=20 levels="none moderate strong" jobs=2 out=out/closed-loop build=$src/build
while [ $# -gt 0 ]; do
  case $1 in
    --seeds) seeds=$2; shift 2 ;;
    --levels) levels=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --build) build=$2; shift 2 ;;
    *) echo "closed-loop-results: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ $seeds =~ ^[1-9][0-9]*$ ]] || { echo "closed-loop-results: --seeds = '$seeds': must be a positive integer" >&2; exit 2; }
[[ $jobs =~ ^[1-9][0-9]*$ ]] || { echo "closed-loop-results: --jobs = '$jobs': must be a positive integer" >&2; exit 2; }
demo=$build/bin/apiary-demo
[ -x "$demo" ] || { echo "closed-loop-results: $demo not found: build first (scripts/build.sh)" >&2; exit 2; }
mkdir -p "$out"

run() {  # run LEVEL MODE SEED SLOT
  local level=$1 mode=$2 seed=$3 slot=$4 period=0
  [ "$mode" = closed ] && period=10
  local name=$level-$mode-$seed
  # Domains 150 + slot: one per concurrent run.
  "$demo" --domain $((150 + slot)) --workers 0 --security off --disturbance "$level" --seed "$seed" \
    --replan-period-s "$period" --logs "$out/$name" --output "$out/$name.json" --timeout-s 200 \
    --planner-arg=--evals=30000 --planner-arg=--starts=2 --deadline-s 8 \
    --planner-arg=--seed="$seed" > "$out/$name.log" 2>&1 || true
}

slot=0
for level in $levels; do
  for seed in $(seq 1 "$seeds"); do
    for mode in open closed; do
      run "$level" "$mode" "$seed" "$slot" &
      slot=$(( (slot + 1) % jobs ))
      while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do sleep 0.2; done
    done
  done
done
wait

python3 - "$out" "$seeds" "$levels" <<'PY'
import re, statistics, sys
out, seeds, levels = sys.argv[1], int(sys.argv[2]), sys.argv[3].split()
print("| level | loop | runs | worst UAV error, median (m) | worst UAV error, worst (m) | median UAV error, median (m) | worst < 10 m | true breaches | revisions (median) | slowest revision (s, worst) |")
print("|---|---|---|---|---|---|---|---|---|---|")
for level in levels:
    for mode in ("open", "closed"):
        worst, median, breaches, revs, slow, ok, runs = [], [], 0, [], [], 0, 0
        for seed in range(1, seeds + 1):
            try:
                text = open(f"{out}/{level}-{mode}-{seed}.log").read()
            except OSError:
                continue
            rows = re.findall(r"^\s+\d+\s+\S+\s+\S+\s+\S+\s+(\S+)(?:\s+OUT)?$", text, re.M)
            if not rows:
                continue
            runs += 1
            e = sorted(float(r) for r in rows)
            worst.append(e[-1])
            median.append(statistics.median(e))
            ok += e[-1] < 10
            if "BREACH" in text:
                breaches += 1
            m = re.search(r"closed loop: (\d+) revisions? published.*slowest ([0-9.e+-]+) s", text)
            if m:
                revs.append(int(m.group(1)))
                slow.append(float(m.group(2)))
        if not runs:
            print(f"| {level} | {mode} | 0 | - | - | - | - | - | - | - |")
            continue
        print(f"| {level} | {mode} | {runs} | {statistics.median(worst):.3g} | {max(worst):.3g} | "
              f"{statistics.median(median):.3g} | {ok}/{runs} | {breaches} | "
              f"{statistics.median(revs) if revs else '-'} | {max(slow) if slow else '-'} |")
PY
