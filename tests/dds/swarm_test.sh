#!/usr/bin/env bash
# Multi-process DDS integration tests on loopback. Usage: swarm_test.sh BIN_DIR SRC_DIR CASE DOMAIN
# Each case runs on its own domain, bounds every wait, and stops everything it started.
set -euo pipefail
bin=$1; src=$2; case=$3; domain=$4
scenario=$src/config/scenarios/paper_v5.yaml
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
fail() { echo "FAIL ($case): $*"; for f in "$tmp"/*.log; do echo "--- $f"; tail -n 20 "$f"; done; exit 1; }

start_agents() {  # start_agents ID...
  for id in "$@"; do
    "$bin/apiary-agent" --scenario "$scenario" --uav "$id" --domain "$domain" --max-wall-s 120 \
      > "$tmp/agent$id.log" 2>&1 &
    pids+=($!)
  done
}
start_workers() {  # start_workers N
  for w in $(seq 1 "$1"); do
    "$bin/apiary-worker" --name "worker$w" --domain "$domain" > "$tmp/worker$w.log" 2>&1 &
    pids+=($!)
    eval "worker${w}_pid=$!"
  done
}
stop_all() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
}
plan() {  # plan OUT WORKERS [extra planner args]
  local out=$1 workers=$2; shift 2
  timeout 120 "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --evals "${evals:-20000}" --starts 1 --seed 3 \
    --threads 1 --progress never --min-workers "$workers" --worker-wait-s 15 --output "$out" "$@" \
    > "$tmp/planner.out" 2> "$tmp/planner.log" || fail "planner exited with $?"
  cat "$tmp/planner.out" >> "$tmp/planner.log"
}
# The deterministic part of a plan file: decision vector and objective, as text.
core() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(json.dumps([d['decision_vector'], d['objective']]))" "$1"; }

case $case in
  demo)
    timeout 300 "$bin/apiary-demo" --domain "$domain" --logs "$tmp/demo-logs" --output "$tmp/plan.json" \
      --planner-arg=--evals=20000 --planner-arg=--starts=1 --timeout-s 200 > "$tmp/demo.log" 2>&1 || fail "demo exited with $?"
    grep -q "breaches seen by the agents: 0; agents arrived: 5 of 5" "$tmp/demo.log" || fail "summary"
    grep -q "demo: OK" "$tmp/demo.log" || fail "demo not OK"
    cat "$tmp/demo.log" | tail -n 12
    ;;
  workers)
    # Every run starts from fresh agents (a flown plan moves them); workers persist.
    start_agents 1 2 3 4 5; plan "$tmp/local.json" 0; stop_all
    start_workers 1; start_agents 1 2 3 4 5; plan "$tmp/one.json" 1; stop_all
    grep -q "workers used: worker1$" "$tmp/planner.log" || fail "worker1 unused"
    start_workers 3; start_agents 1 2 3 4 5; plan "$tmp/three.json" 3; stop_all
    grep -q "workers used: worker1,worker2,worker3" "$tmp/planner.log" || fail "not all 3 workers used"
    [ "$(core "$tmp/local.json")" = "$(core "$tmp/one.json")" ] || fail "0 vs 1 worker plans differ"
    [ "$(core "$tmp/one.json")" = "$(core "$tmp/three.json")" ] || fail "1 vs 3 worker plans differ"
    echo "plans with 0, 1 and 3 workers are byte-identical"
    ;;
  kill)
    # A long enough run (60,000 evaluations) that the kill lands mid-run.
    start_workers 3; start_agents 1 2 3 4 5; evals=60000 plan "$tmp/ref.json" 3; stop_all
    start_workers 3; start_agents 1 2 3 4 5
    ( timeout 120 "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --evals 60000 --starts 1 --seed 3 \
        --threads 1 --progress never --min-workers 3 --worker-wait-s 15 --output "$tmp/killed.json" \
        > "$tmp/planner.out" 2> "$tmp/planner.log"; echo $? > "$tmp/planner.rc" ) &
    planner_job=$!
    # Kill worker2 once the optimisation is under way.
    for _ in $(seq 1 200); do grep -q "holds job" "$tmp/worker2.log" 2>/dev/null && break; sleep 0.05; done
    sleep 0.3
    kill -9 "$worker2_pid"
    echo "killed worker2 (pid $worker2_pid) mid-run"
    wait "$planner_job"
    [ "$(cat "$tmp/planner.rc")" = 0 ] || fail "planner exited with $(cat "$tmp/planner.rc")"
    cat "$tmp/planner.out" >> "$tmp/planner.log"
    grep -q "worker 'worker2' silent" "$tmp/planner.log" || fail "planner never noticed the dead worker"
    [ "$(core "$tmp/ref.json")" = "$(core "$tmp/killed.json")" ] || fail "plan differs after a worker died"
    grep -o "chunks .* duplicate" "$tmp/planner.out" || true
    echo "plan after kill -9 of a worker is byte-identical"
    ;;
  missing)
    start_agents 1 2 3 5
    set +e
    timeout 60 "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --cycles 5 --progress never \
      --state-timeout-s 3 > "$tmp/planner.out" 2> "$tmp/planner.log"
    rc=$?
    set -e
    [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] || fail "planner exit status $rc: expected a failure of its own"
    grep -q "no holding state from UAV 4 within 3 s" "$tmp/planner.log" || fail "planner did not name UAV 4"
    grep "no holding state" "$tmp/planner.log"
    ;;
  inject)
    start_workers 1; start_agents 1 2 3 4 5; plan "$tmp/ref.json" 1; stop_all
    start_workers 1; start_agents 1 2 3 4 5
    "$bin/apiary-inject" --domain "$domain" --uav 2 --worker worker1 --seconds 6 > "$tmp/inject.log" 2>&1 &
    pids+=($!)
    sleep 1
    plan "$tmp/injected.json" 1
    grep -q "rejected state of UAV 2" "$tmp/planner.log" || fail "planner did not reject the NaN state"
    grep -q "rejected a result from 'intruder': job_id = 999999" "$tmp/planner.log" || fail "planner did not reject the foreign result"
    grep -q "rejected batch .*candidates has 75 values: must be count x dimension = 152" "$tmp/worker1.log" \
      || fail "worker did not reject the wrong-size batch"
    grep -q "rejected state of UAV 2" "$tmp/agent1.log" || fail "agent 1 did not reject the NaN state"
    [ "$(core "$tmp/ref.json")" = "$(core "$tmp/injected.json")" ] || fail "plan differs under injected samples"
    grep -o "rejected samples [0-9]*" "$tmp/planner.out"
    grep -m1 "candidates has 75 values" "$tmp/worker1.log"
    echo "malformed samples were rejected and counted; the plan is unchanged"
    ;;
  request)
    start_agents 1 2 3 4 5
    start_workers 1
    "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --serve --starts 1 --progress never --threads 1 \
      > "$tmp/planner.out" 2> "$tmp/planner.log" &
    pids+=($!)
    # A ground station asks for a line abreast instead of the scenario's V.
    timeout 60 "$bin/apiary-station" --domain "$domain" request --id 7 --evals 20000 --seed 2 \
      --target -20000 0 0 -10000 0 0 0 0 0 10000 0 0 20000 0 0 > "$tmp/station.log" 2>&1 \
      || fail "station request failed: $(cat "$tmp/station.log")"
    grep -q "status job .* done" "$tmp/station.log" || fail "no done status"
    cat "$tmp/station.log"
    for _ in $(seq 1 100); do grep -q "accepted plan" "$tmp/agent4.log" && break; sleep 0.05; done
    grep -q "accepted plan" "$tmp/agent4.log" || fail "agent 4 got no plan"
    # A malformed request is rejected with a reason, and the planner keeps serving.
    if timeout 30 "$bin/apiary-station" --domain "$domain" request --id 8 --target 1 2 3 > "$tmp/bad.log" 2>&1; then
      fail "a malformed request was accepted"
    fi
    grep -q "target_offsets_m has 3 values: must have 3 per UAV (15) or none" "$tmp/bad.log" || fail "$(cat "$tmp/bad.log")"
    cat "$tmp/bad.log"
    ;;
  *) fail "unknown case" ;;
esac
echo "swarm test $case: ok"
