#!/usr/bin/env bash
# The ground station's recording and live view (docs/recording.md, docs/live-view.md), against
# a real demo swarm on loopback and a domain of its own.
# Usage: station_test.sh BIN_DIR SRC_DIR CASE DOMAIN    CASE: record | serve
# Bounded in time; stops everything it started (trap), keeps the logs with KEEP_TMP=1.
set -euo pipefail
bin=$1; src=$2; case=$3; domain=$4
py=/usr/bin/python3  # Debian's, with python3-matplotlib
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
fail() { echo "FAIL ($case): $*"; for f in "$tmp"/*.log "$tmp"/demo-logs/planner.log; do [ -f "$f" ] && { echo "--- $f"; tail -n 20 "$f"; }; done; exit 1; }

# The demo, small and plain (the station needs no credentials of the demo's own deployment).
demo() {
  timeout 200 "$bin/apiary-demo" --domain "$domain" --security off --logs "$tmp/demo-logs" \
    --output "$tmp/plan.json" --planner-arg=--evals=20000 --planner-arg=--starts=1 \
    --deadline-s 8 --timeout-s 150 > "$tmp/demo.log" 2>&1 || fail "demo exited with $?"
  grep -q "demo: OK" "$tmp/demo.log" || fail "demo not OK"
}
wait_for() {  # wait_for FILE PATTERN SECONDS
  for _ in $(seq 1 $(( $3 * 20 ))); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.05; done
  fail "no '$2' in $1 within $3 s"
}

case $case in
  record)
    "$bin/apiary-station" --domain "$domain" record "$tmp/rec.jsonl" > "$tmp/station.log" 2>&1 &
    station=$!; pids+=($station)
    wait_for "$tmp/station.log" "recording" 10
    # NaN states of UAV 2 from an intruder while the swarm plans: flagged, never fatal.
    ( sleep 3; timeout 20 "$bin/apiary-inject" --domain "$domain" --uav 2 --worker worker1 \
        --seconds 4 > "$tmp/inject.log" 2>&1 ) &
    pids+=($!)
    demo
    kill -INT "$station"
    for _ in $(seq 1 100); do kill -0 "$station" 2>/dev/null || break; sleep 0.05; done
    wait "$station" || fail "the recorder exited with $? after SIGINT"
    grep -q "recorded [0-9]* samples" "$tmp/station.log" || fail "no summary: $(cat "$tmp/station.log")"
    grep "recorded" "$tmp/station.log"
    "$py" - "$tmp/rec.jsonl" <<'EOF' || fail "the recording does not hold what it should"
import json, sys
lines = open(sys.argv[1]).read().splitlines()
recs = [json.loads(l) for l in lines]  # every line parses
h = recs[0]
assert h["record"] == "header" and h["format"] == "apiary-recording" and h["version"] == 1, h
for kind in ("header", "sample", "planned_track", "note", "end"):
    assert kind in h["schema"], kind
assert recs[-1]["record"] == "end", recs[-1]
samples = [r for r in recs if r["record"] == "sample"]
for r in samples:
    assert set(r) >= {"t_recv_ns", "topic", "type", "sample"}, r
    assert isinstance(r["t_recv_ns"], int) and r["t_recv_ns"] > 1.7e18, r["t_recv_ns"]
ok = [r for r in samples if "flags" not in r]
ids = {1, 2, 3, 4, 5}
states = {r["sample"]["uav_id"] for r in ok if r["type"] == "UavState_"}
assert states == ids, f"states of UAVs {sorted(states)}"
plans = {r["sample"]["uav_id"] for r in ok if r["type"] == "ControlPlan_"}
assert plans == ids, f"plans of UAVs {sorted(plans)}"
tracks = {r["uav_id"] for r in recs if r["record"] == "planned_track"}
assert tracks == ids, f"planned tracks of UAVs {sorted(tracks)}"
phases = {r["sample"]["phase"] for r in ok if r["type"] == "PlannerStatus_"}
assert {2, 3} <= phases, f"status phases {sorted(phases)}: want optimising (2) and done (3)"
arrived = {r["sample"]["uav_id"] for r in ok if r["type"] == "AgentReport_" and r["sample"]["kind"] == 4}
assert arrived == ids, f"arrivals of UAVs {sorted(arrived)}"
nan = [r for r in samples if r["type"] == "UavState_" and r["sample"]["uav_id"] == 2 and "flags" in r]
assert nan and "x_m = nan: must be finite" in nan[0]["flags"][0], "the NaN states were not flagged"
assert nan[0]["sample"]["x_m"] is None, nan[0]["sample"]
assert recs[-1]["samples"] == len(samples) and recs[-1]["flagged"] == len(nan), recs[-1]
print(f"recording: {len(recs)} records, {len(samples)} samples, states of UAVs {sorted(states)}, "
      f"plans and planned tracks of all, status phases {sorted(phases)}, {len(nan)} NaN states flagged")
EOF
    "$py" "$src/scripts/plot_recording.py" "$tmp/rec.jsonl" "$tmp/fig" > "$tmp/plot.log" 2>&1 \
      || fail "plot_recording.py: $(cat "$tmp/plot.log")"
    # An interrupted recording (its last line cut, no end record) is still drawn.
    head -c "$(( $(stat -c %s "$tmp/rec.jsonl") * 2 / 3 ))" "$tmp/rec.jsonl" > "$tmp/cut.jsonl"
    "$py" "$src/scripts/plot_recording.py" "$tmp/cut.jsonl" "$tmp/cut" > "$tmp/cut.log" 2>&1 \
      || fail "plot_recording.py on a cut recording: $(cat "$tmp/cut.log")"
    grep -q "interrupted" "$tmp/cut.log" || fail "no warning for the cut recording"
    "$py" - "$tmp/fig" <<'EOF' || fail "the figures"
import os, sys
import matplotlib.image as mpimg
import numpy as np
for name in ("trajectories", "distances", "controls", "planner"):
    p = os.path.join(sys.argv[1], name + ".png")
    assert os.path.getsize(p) > 10000, (p, os.path.getsize(p))
    img = mpimg.imread(p)
    colours = len(np.unique((img[..., :3] * 255).astype(np.uint8).reshape(-1, 3), axis=0))
    assert colours > 50, (p, colours)
    print(f"{name}.png: {os.path.getsize(p)} bytes, {colours} colours")
EOF
    ;;
  *)
    echo "unknown case $case"; exit 2 ;;
esac
echo "PASS ($case)"
