#!/usr/bin/env bash
# Cross-vendor test: a Cyclone DDS 0.10 ground station (tests/interop/cyclone) against Apiary's
# Fast DDS swarm on loopback.
# Usage: cyclone_test.sh BIN_DIR SRC_DIR DOMAIN STATION_BINARY [plain|secure]
# Five agents and a planner with --serve (evaluating in process: the farm is not under test)
# run on a domain of their own; the Cyclone station sends a formation request, watches the
# planner's status and every UAV's states, plan and reports until the swarm has arrived, sends
# a malformed request that must be refused, and compares the plans it read with the plan file
# the planner wrote. `secure`: every process and the station with DDS Security, and a Cyclone
# station without credentials must read nothing. Every wait is bounded; everything started is
# stopped on exit. Exit 77 (SKIP) without Cyclone DDS.
set -euo pipefail
bin=$1; src=$2; domain=$3; station=${4:-}; mode=${5:-plain}
if [ -z "$station" ] || [ ! -x "$station" ]; then
  echo "SKIP: no Cyclone DDS station was built (Cyclone DDS 0.10 not found at configure time:" \
    "Debian packages cyclonedds-dev and cyclonedds-tools, scripts/debian-packages.txt)"
  exit 77
fi
for b in apiary-agent apiary-planner; do
  [ -x "$bin/$b" ] || { echo "FAIL: $bin/$b is missing (build it first)"; exit 1; }
done
scenario=$src/config/scenarios/paper_v5.yaml
export CYCLONEDDS_URI="file://$src/tests/interop/cyclone/cyclonedds-loopback.xml"
tmp=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  [ -n "${KEEP_TMP:-}" ] && echo "logs kept in $tmp" || rm -rf "$tmp"
}
trap cleanup EXIT
# With security, every process (the Cyclone station too) gets its identity from a fresh
# deployment (scripts/apiary-security.sh, docs/security.md); plain mode otherwise.
dep=""
if [ "$mode" = secure ]; then
  dep="$tmp/deployment"
  # Signed submessages: without them Fast DDS 2.9's writers never matched Cyclone's readers.
  "$src/scripts/apiary-security.sh" create "$dep" --uavs 1,2,3,4,5 \
    --metadata-protection SIGN > /dev/null
fi
sec() { [ -n "$dep" ] && echo "--security $dep/$1" || true; }
fail() { echo "FAIL: $*"; for f in "$tmp"/*.log; do echo "--- $f"; tail -n 25 "$f"; done; exit 1; }

# A deadline that leaves the search uncut on a loaded machine (the plan must pass its certificate).
deadline=20
# One simulated clock for the swarm (docs/closed-loop.md), 20 simulated s per wall s.
scale=20
epoch=$(python3 -c "import time; print('%.3f' % (time.time() + 1))")
for id in 1 2 3 4 5; do
  # shellcheck disable=SC2046
  "$bin/apiary-agent" --scenario "$scenario" --uav "$id" --domain "$domain" --max-wall-s 150 \
    --sim-epoch "$epoch" --time-scale "$scale" --start-sim-s 0 $(sec "agent$id") > "$tmp/agent$id.log" 2>&1 &
  pids+=($!)
done
# Open loop (--replan-period-s 0): the plans on DDS are the plan file's, revision 1.
"$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --serve --starts 1 --threads 1 \
  --progress never --sim-epoch "$epoch" --time-scale "$scale" --deadline-s "$deadline" --replan-period-s 0 \
  --output "$tmp/plan.json" $(sec planner) > "$tmp/planner.out" 2> "$tmp/planner.log" &
pids+=($!)

# The Cyclone station asks for a line abreast instead of the scenario's V.
start=$(date +%s.%N)
set +e
timeout 150 "$station" --domain "$domain" --plan "$tmp/plan.json" --id 7 --evals 20000 --seed 2 \
  --target -20000 0 0 -10000 0 0 0 0 0 10000 0 0 20000 0 0 --bad-request --timeout-s 120 $(sec station) \
  > "$tmp/station.log" 2>&1
rc=$?
set -e
cat "$tmp/station.log"
[ "$rc" = 0 ] || fail "the Cyclone station exited with $rc"
grep -q "^cyclone-station: [0-9]* checks, 0 failed$" "$tmp/station.log" || fail "station summary"
grep -q "rejected formation request 8: target_offsets_m has 3 values" "$tmp/planner.log" \
  || fail "the planner did not log the malformed request"
for id in 1 2 3 4 5; do
  grep -q "arrived at" "$tmp/agent$id.log" || fail "agent $id did not log its arrival"
done
echo "the Cyclone station drove and watched the Fast DDS swarm in" \
  "$(python3 -c "import sys,time; print('%.1f' % (time.time() - float(sys.argv[1])))" "$start") s"
if [ -n "$dep" ]; then
  grep -q "Security is OFF" "$tmp"/*.log && fail "a process ran in plain mode"
  # A Cyclone station without credentials matches nothing of the secured swarm.
  set +e
  timeout 30 "$station" --domain "$domain" --timeout-s 5 > "$tmp/plain-station.log" 2>&1
  rc=$?
  set -e
  cat "$tmp/plain-station.log"
  [ "$rc" = 2 ] && grep -q "read so far: 0 statuses, 0 UAV states; 0 request readers matched" \
    "$tmp/plain-station.log" || fail "a Cyclone station without credentials read from the secured swarm"
fi
echo "interop test (cyclone, $mode): ok"
