#!/usr/bin/env bash
# The ground station's recording and live view (docs/recording.md, docs/live-view.md), against
# a real demo swarm on loopback and a domain of its own.
# Usage: station_test.sh BIN_DIR SRC_DIR CASE DOMAIN    CASE: record | serve
# Bounded in time; stops everything it started (trap), keeps the logs with KEEP_TMP=1.
set -euo pipefail
bin=$1; src=$2; case=$3; domain=$4
# serve, as root: the whole case runs in a fresh network namespace with only lo up, so that
# nothing it starts (Chromium above all) can reach another host. Elsewhere Chromium's own
# flags below keep it off the network.
if [ "$case" = serve ] && [ -z "${APIARY_STATION_NETNS:-}" ] && [ "$(id -u)" = 0 ] \
   && unshare -n true 2> /dev/null; then
  exec unshare -n -- env APIARY_STATION_NETNS=1 bash -c 'ip link set lo up && exec "$0" "$@"' \
    "$0" "$@"
fi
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

# The demo, small and plain (the station needs no credentials of the demo's own deployment),
# in the background: start_demo DEADLINE_S, then finish_demo.
start_demo() {
  timeout 200 "$bin/apiary-demo" --domain "$domain" --security off --logs "$tmp/demo-logs" \
    --output "$tmp/plan.json" --planner-arg=--evals=20000 --planner-arg=--starts=1 \
    --deadline-s "$1" --timeout-s 150 > "$tmp/demo.log" 2>&1 &
  demo_pid=$!; pids+=($demo_pid)
}
finish_demo() {
  wait "$demo_pid" || fail "demo exited with $?"
  grep -q "demo: OK" "$tmp/demo.log" || fail "demo not OK"
}
wait_for() {  # wait_for FILE PATTERN SECONDS
  for _ in $(seq 1 $(( $3 * 20 ))); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.05; done
  fail "no '$2' in $1 within $3 s"
}
# Chromium off the network: no background services, and every host name but 127.0.0.1
# unresolvable.
chrome=(chromium --headless --no-sandbox --disable-gpu --user-data-dir="$tmp/chrome"
        --no-first-run --no-default-browser-check --disable-background-networking
        --disable-component-update --disable-sync --disable-default-apps --disable-extensions
        --disable-client-side-phishing-detection --disable-domain-reliability --no-pings
        --disable-breakpad --metrics-recording-only
        --disable-features=Translate,MediaRouter,OptimizationHints,AutofillServerCommunication
        "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1" --virtual-time-budget=8000)
dom() {  # dom URL: the page's DOM once its scripts ran, into $tmp/dom.html
  HOME=$tmp timeout 90 "${chrome[@]}" --dump-dom "$1" > "$tmp/dom.html" 2> "$tmp/chrome.log" \
    || fail "chromium --dump-dom exited with $?"
}
text() { grep -o "id=\"$1\">[^<]*" "$tmp/dom.html" | sed 's/.*>//'; }

# The page's words against scripted streams (tests/station/page_stream.py: no DDS): after a
# job completes, the search's evaluations and the certified plan's figures, labelled; every
# event; the pair distances; a plan that failed its certificate NOT CERTIFIED, never
# "certified", "passed" or "feasible"; while the starts are refined (statuses with no J), the
# search's last figures. Up to 3 tries each (the dump can come before the
# stream's bytes).
page_cases() {
  for c in passed failed refining; do
    "$py" "$src/tests/station/page_stream.py" "$src/planner/apiary-station/web/live.html" "$c" \
      > "$tmp/page-$c.out" 2>&1 &
    local server=$!; pids+=($server)
    wait_for "$tmp/page-$c.out" "serving" 10
    local url; url=$(grep -o "http://127.0.0.1:[0-9]*/" "$tmp/page-$c.out")
    for try in 1 2 3; do
      dom "$url"
      "$py" "$src/tests/station/page_stream.py" check "$c" "$tmp/dom.html" > "$tmp/page-check.log" 2>&1 && break
      [ "$try" = 3 ] && fail "the page against the '$c' stream: $(cat "$tmp/page-check.log")"
    done
    cat "$tmp/page-check.log"
    kill "$server" 2> /dev/null || true
  done
}

case $case in
  record)
    # Silence explained, on this test's domain while nothing runs there yet (issue 22): a
    # station that hears nothing says what may be wrong after --silence-s, and again at 4x.
    timeout 60 "$bin/apiary-station" --domain "$domain" --silence-s 1 watch --seconds 6 \
      > "$tmp/silent-watch.out" 2> "$tmp/silent-watch.log" || fail "watch exited with $?"
    grep -q "warning: nothing received on domain $domain after 1 s" "$tmp/silent-watch.log" \
      || fail "no silence hint from watch: $(cat "$tmp/silent-watch.log")"
    grep -q "no other DDS participant was found" "$tmp/silent-watch.log" || fail "the hint: nobody found"
    grep -q "  - no swarm is running" "$tmp/silent-watch.log" || fail "the hint: no swarm"
    grep -q "use --network default" "$tmp/silent-watch.log" || fail "the hint: the network"
    grep -q "still nothing received on domain $domain after 4 s" "$tmp/silent-watch.log" \
      || fail "no second hint at 4 x --silence-s: $(cat "$tmp/silent-watch.log")"
    [ "$(grep -c "nothing received" "$tmp/silent-watch.log")" -le 3 ] || fail "the hint spams"
    echo "watch on an empty domain: $(grep -c "nothing received" "$tmp/silent-watch.log") hints in 6 s"
    sed -n '/nothing received/,/silence-s 0/p' "$tmp/silent-watch.log" | head -n 8
    # A secured participant (a worker of a deployment) and a recorder without credentials:
    # the hint names the participant and DDS Security; with the station's identity the same
    # recorder reads the worker's announcements.
    "$src/scripts/apiary-security.sh" create "$tmp/dep" --uavs 1 --workers worker1 \
      > "$tmp/security.log" 2>&1 || fail "apiary-security.sh: $(cat "$tmp/security.log")"
    timeout 60 "$bin/apiary-worker" --name worker1 --domain "$domain" --threads 1 \
      --security "$tmp/dep/worker-worker1" > "$tmp/sec-worker.log" 2>&1 &
    worker=$!; pids+=($worker)
    wait_for "$tmp/sec-worker.log" "ready on domain" 20
    timeout 60 "$bin/apiary-station" --domain "$domain" --silence-s 1 record "$tmp/silent.jsonl" \
      --seconds 6 > "$tmp/silent-record.log" 2>&1 || fail "record exited with $?"
    grep -q "other DDS participant was found there (worker1), but none of their writers matches" \
      "$tmp/silent-record.log" || fail "the hint does not name the secured worker: $(cat "$tmp/silent-record.log")"
    grep -q "  - DDS Security: the swarm is secured .* --security DEPLOY/station" "$tmp/silent-record.log" \
      || fail "the hint does not name DDS Security and --security"
    echo "record without credentials beside a secured worker:"
    grep -m1 -A1 "(worker1), but none" "$tmp/silent-record.log"
    timeout 60 "$bin/apiary-station" --domain "$domain" --silence-s 1 --security "$tmp/dep/station" \
      record "$tmp/secured.jsonl" --seconds 8 > "$tmp/secured-record.log" 2>&1 || fail "record exited with $?"
    grep -q '"type":"WorkerAnnounce_"' "$tmp/secured.jsonl" || fail "with credentials: no announcement"
    if grep -q "nothing received" "$tmp/secured-record.log"; then  # a slow handshake: then it ended
      grep -q "receiving samples now" "$tmp/secured-record.log" || fail "the silence did not end"
    fi
    echo "record with the station's identity: $(grep -c WorkerAnnounce_ "$tmp/secured.jsonl") announcements"
    kill "$worker"; wait "$worker" 2> /dev/null || true
    "$bin/apiary-station" --domain "$domain" record "$tmp/rec.jsonl" > "$tmp/station.log" 2>&1 &
    station=$!; pids+=($station)
    wait_for "$tmp/station.log" "recording" 10
    start_demo 15
    # NaN states of UAV 2 from an intruder while the swarm plans: flagged, never fatal.
    sleep 3
    timeout 20 "$bin/apiary-inject" --domain "$domain" --uav 2 --worker worker1 --seconds 4 \
      > "$tmp/inject.log" 2>&1 &
    pids+=($!)
    finish_demo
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
    # Every line against docs/recording.schema.json (each sample type's fields from the IDL),
    # and a record that breaks it is refused with its line and field.
    "$py" "$src/scripts/recording_schema.py" "$tmp/rec.jsonl" > "$tmp/schema.log" 2>&1 \
      || fail "the recording breaks its schema: $(head -n 20 "$tmp/schema.log")"
    cat "$tmp/schema.log"
    { head -n 1 "$tmp/rec.jsonl"
      echo '{"record":"sample","t_recv_ns":1800000000000000000,"topic":"rt/apiary/uav2/state","type":"UavState_","sample":{"uav_id":2}}'
    } > "$tmp/bad.jsonl"
    if "$py" "$src/scripts/recording_schema.py" "$tmp/bad.jsonl" > "$tmp/bad-schema.log" 2>&1; then
      fail "a state without its fields passed the schema"
    fi
    grep -q "bad.jsonl:2: sample: 'seq' is a required property" "$tmp/bad-schema.log" \
      || fail "the schema's refusal: $(cat "$tmp/bad-schema.log")"
    "$py" "$src/scripts/plot_recording.py" "$tmp/rec.jsonl" "$tmp/fig" > "$tmp/plot.log" 2>&1 \
      || fail "plot_recording.py: $(cat "$tmp/plot.log")"
    # An interrupted recording (its last line cut, no end record) is still drawn.
    head -c "$(( $(stat -c %s "$tmp/rec.jsonl") * 2 / 3 ))" "$tmp/rec.jsonl" > "$tmp/cut.jsonl"
    "$py" "$src/scripts/plot_recording.py" "$tmp/cut.jsonl" "$tmp/cut" > "$tmp/cut.log" 2>&1 \
      || fail "plot_recording.py on a cut recording: $(cat "$tmp/cut.log")"
    grep -q "interrupted" "$tmp/cut.log" || fail "no warning for the cut recording"
    "$py" "$src/scripts/recording_schema.py" --partial "$tmp/cut.jsonl" > "$tmp/cut-schema.log" 2>&1 \
      || fail "the cut recording's whole lines break the schema: $(head -n 20 "$tmp/cut-schema.log")"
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
  serve)
    if [ -n "${APIARY_STATION_NETNS:-}" ]; then
      echo "in a network namespace of its own, links: $(ip -o link | awk -F': ' '{print $2}' | tr '\n' ' ')"
    else
      echo "no network namespace (not root, or unshare refused): Chromium's flags keep it off the network"
    fi
    command -v chromium > /dev/null || fail "chromium is not installed (scripts/debian-packages.txt)"
    page_cases
    "$bin/apiary-station" --domain "$domain" --silence-s 1 serve --port 0 --client-queue-kb 64 \
      > "$tmp/serve.out" 2> "$tmp/serve.log" &
    server=$!; pids+=($server)
    wait_for "$tmp/serve.out" "live view on" 10
    url=$(grep -o "http://127.0.0.1:[0-9]*/" "$tmp/serve.out")
    port=$(echo "$url" | grep -o "[0-9]*/$" | tr -d /)
    echo "serving $url"
    # Nothing on the domain yet: the station explains it on stderr and on the page.
    wait_for "$tmp/serve.log" "warning: nothing received on domain $domain after 1 s" 20
    for try in 1 2 3; do
      dom "$url"
      silence=$(text silence)
      echo "the page says (try $try): $silence"
      case "$silence" in *"nothing received on domain $domain after"*) break ;; esac
      [ "$try" = 3 ] && fail "the page does not show the silence"
    done
    # The demo; the browser comes once the swarm flies (the planning is over by then).
    start_demo 15
    # Misbehaving clients meanwhile (tests/station/bad_clients.py).
    "$py" "$src/tests/station/bad_clients.py" "$port" > "$tmp/clients.log" 2>&1 &
    clients=$!; pids+=($clients)
    wait_for "$tmp/demo-logs/agent1.log" "flying plan" 150
    wait_for "$tmp/clients.log" "ws-garbage" 60
    wait_for "$tmp/serve.log" "dropped a client that does not keep up" 90
    kill "$clients" 2> /dev/null || true
    cat "$tmp/clients.log"
    grep "dropped a client" "$tmp/serve.log"
    [ "$(grep -c "closed after" "$tmp/clients.log")" = 3 ] || fail "a misbehaving client was not cut off"
    grep -q "connect-close: ok" "$tmp/clients.log" || fail "connect-close"
    kill -0 "$server" 2> /dev/null || fail "the server died"
    grep -q "receiving samples now" "$tmp/serve.log" || fail "the station did not say the silence ended"
    # The DOM is dumped when the virtual-time budget is spent, which can come before the
    # snapshot's bytes have arrived in real time: up to 3 tries.
    for try in 1 2 3; do
      dom "$url"
      uavs=$(text uav-count); phase=$(text phase); link=$(text connection)
      pmin=$(text pair-min); pmax=$(text pair-max); silence=$(text silence)
      echo "the page says (try $try): UAVs $uavs, phase $phase, link $link, pair distance now $pmin to $pmax, silence '$silence'"
      [ "$uavs" = 5 ] && break
    done
    [ "$uavs" = 5 ] || fail "the page shows $uavs UAVs, not 5"
    [ -z "$silence" ] || fail "the page still shows the silence: $silence"
    case "$pmin $pmax" in *km*km) ;; *) fail "no pair distances on the page: '$pmin' '$pmax'" ;; esac
    case "$phase" in
      waiting-for-states | optimising | done | revised | complete) ;;
      *) fail "the page shows phase '$phase'" ;;
    esac
    [ "$link" = live ] || fail "the page's WebSocket is '$link'"
    # Not blank: the UAVs' colours (the page's first five) must show, each in many pixels.
    for try in 1 2 3; do
      HOME=$tmp timeout 90 "${chrome[@]}" --window-size=1220,740 --hide-scrollbars \
        --screenshot="$tmp/shot.png" "$url" > /dev/null 2>> "$tmp/chrome.log" \
        || fail "chromium --screenshot exited with $?"
      if "$py" - "$tmp/shot.png" <<'EOF'; then break; fi
import os, sys
import matplotlib.image as mpimg
import numpy as np
img = (mpimg.imread(sys.argv[1])[..., :3] * 255).astype(np.int32)
colours = len(np.unique(img.reshape(-1, 3), axis=0))
uavs = ["1f77b4", "ff7f0e", "2ca02c", "d62728", "9467bd"]
shown = [int((np.abs(img - [int(c[i:i + 2], 16) for i in (0, 2, 4)]).sum(axis=2) < 40).sum())
         for c in uavs]
print(f"screenshot: {img.shape[1]} x {img.shape[0]} px, {os.path.getsize(sys.argv[1])} bytes, "
      f"{colours} colours, pixels of the UAVs' colours {shown}")
sys.exit(0 if colours > 20 and min(shown) > 100 else 1)
EOF
      [ "$try" = 3 ] && fail "the screenshot shows no swarm"
    done
    if [ -n "${APIARY_SCREENSHOT:-}" ]; then cp "$tmp/shot.png" "$APIARY_SCREENSHOT"; fi
    # Still serving after all that: the page and the health check.
    get() { "$py" -c 'import sys, urllib.request; sys.stdout.write(urllib.request.urlopen(sys.argv[1], timeout=10).read().decode())' "$1"; }
    get "$url" > "$tmp/page.html" || fail "the page no longer loads"
    grep -q 'id="uav-count"' "$tmp/page.html" || fail "the page no longer loads"
    get "${url}healthz" > /dev/null || fail "no health check"
    finish_demo
    kill -INT "$server"
    for _ in $(seq 1 100); do kill -0 "$server" 2>/dev/null || break; sleep 0.05; done
    wait "$server" || fail "the server exited with $? after SIGINT"
    grep "served" "$tmp/serve.log"
    ;;
  *)
    echo "unknown case $case"; exit 2 ;;
esac
echo "PASS ($case)"
