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

# With $dep set (a deployment from scripts/apiary-security.sh), every process is secured.
sec() { [ -n "${dep:-}" ] && echo "--security $dep/$1" || true; }
# One simulated clock per swarm (docs/closed-loop.md): start_agents sets its epoch 1 s ahead,
# when every UAV is at its scenario start state; plan() starts the plan at a fixed instant
# of it, so that two runs plan the same problem bit for bit.
scale=${scale:-40}
start_agents() {  # start_agents ID...
  epoch=$(python3 -c "import time; print('%.3f' % (time.time() + 1))")
  for id in "$@"; do
    # shellcheck disable=SC2046
    "$bin/apiary-agent" --scenario "$scenario" --uav "$id" --domain "$domain" --max-wall-s 120 \
      --sim-epoch "$epoch" --time-scale "$scale" --start-sim-s 0 \
      ${agent_args:+--truth-log "$tmp/truth$id.csv"} --exit-after-arrival \
      $(sec "agent$id") > "$tmp/agent$id.log" 2>&1 &
    pids+=($!)
  done
}
clock() { echo "--sim-epoch $epoch --time-scale $scale"; }
# The plan's start: ${start_wall:-30} wall s after the epoch: the search and refinement must end
# before it, uncut by the deadline, for two runs to be compared (the planner exits once it
# has published: --follow false).
start_at() { echo "--start-at-s $(( ${start_wall:-30} * scale )) --follow false --replan-period-s 0"; }
start_workers() {  # start_workers N
  for w in $(seq 1 "$1"); do
    # shellcheck disable=SC2046
    "$bin/apiary-worker" --name "worker$w" --domain "$domain" $(sec "worker-worker$w") \
      > "$tmp/worker$w.log" 2>&1 &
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
  # shellcheck disable=SC2046
  timeout 120 "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --evals "${evals:-20000}" --starts "${starts:-1}" --seed 3 \
    --threads 1 --progress never --min-workers "$workers" --worker-wait-s 15 --output "$out" $(clock) $(start_at) "$@" \
    > "$tmp/planner.out" 2> "$tmp/planner.log" || fail "planner exited with $?"
  cat "$tmp/planner.out" >> "$tmp/planner.log"
}
plan_bg() {  # plan_bg OUT WORKERS: a 60,000-evaluation plan in the background (planner_job)
  # shellcheck disable=SC2046
  ( timeout 120 "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --evals 60000 --starts 1 --seed 3 \
      --threads 1 --progress never --min-workers "$2" --worker-wait-s 15 --output "$1" $(clock) $(start_at) \
      > "$tmp/planner.out" 2> "$tmp/planner.log"; echo $? > "$tmp/planner.rc" ) &
  planner_job=$!
}
kill_worker2_mid_run() {  # once the optimisation is under way
  for _ in $(seq 1 200); do grep -q "holds job" "$tmp/worker2.log" 2>/dev/null && break; sleep 0.05; done
  sleep 0.3
  kill -9 "$worker2_pid"
}
wait_plan_bg() {
  wait "$planner_job"
  [ "$(cat "$tmp/planner.rc")" = 0 ] || fail "planner exited with $(cat "$tmp/planner.rc")"
  cat "$tmp/planner.out" >> "$tmp/planner.log"
}
fly_closed_loop() {  # fly_closed_loop ID: the swarm and a following planner, until UAV ID flies
  start_agents 1 2 3 4 5
  # shellcheck disable=SC2046
  timeout 120 "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --evals 20000 --starts 1 \
    --threads 1 --progress never $(clock) --deadline-s 10 > "$tmp/planner.out" 2> "$tmp/planner.log" &
  planner=$!; pids+=($planner)
  for _ in $(seq 1 400); do grep -q "flying plan" "$tmp/agent$1.log" && break; sleep 0.05; done
  grep -q "flying plan" "$tmp/agent$1.log" || fail "agent $1 never started flying"
}
# The deterministic part of a plan file: decision vector and objective, as text.
core() { /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(json.dumps([d['decision_vector'], d['objective']]))" "$1"; }

case $case in
  demo)
    timeout 300 "$bin/apiary-demo" --domain "$domain" --logs "$tmp/demo-logs" --output "$tmp/plan.json" \
      --planner-arg=--evals=20000 --planner-arg=--starts=1 --deadline-s 15 --timeout-s 200 > "$tmp/demo.log" 2>&1 || fail "demo exited with $?"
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
    # Four starts side by side, their batches travelling together (docs/dds.md).
    start_agents 1 2 3 4 5; starts=4 evals=80000 plan "$tmp/local4.json" 0; stop_all
    start_workers 3; start_agents 1 2 3 4 5; starts=4 evals=80000 plan "$tmp/three4.json" 3; stop_all
    grep -q "workers used: worker1,worker2,worker3" "$tmp/planner.log" || fail "not all 3 workers used (4 starts)"
    [ "$(core "$tmp/local4.json")" = "$(core "$tmp/three4.json")" ] || fail "4 starts: 0 vs 3 worker plans differ"
    # ... and with the planner taking chunks itself while it waits.
    start_workers 3; start_agents 1 2 3 4 5; starts=4 evals=80000 plan "$tmp/helped.json" 3 --planner-helps true; stop_all
    grep -q "[1-9][0-9]* by the planner" "$tmp/planner.log" || fail "the planner took no chunk (--planner-helps)"
    [ "$(core "$tmp/three4.json")" = "$(core "$tmp/helped.json")" ] || fail "4 starts: plans differ with --planner-helps"
    echo "plans of 4 side-by-side starts with 0 and 3 workers, and 3 workers helped by the planner, are byte-identical"
    ;;
  kill)
    # A long enough run (60,000 evaluations) that the kill lands mid-run.
    start_workers 3; start_agents 1 2 3 4 5; evals=60000 plan "$tmp/ref.json" 3; stop_all
    start_workers 3; start_agents 1 2 3 4 5
    plan_bg "$tmp/killed.json" 3
    kill_worker2_mid_run
    echo "killed worker2 (pid $worker2_pid) mid-run"
    wait_plan_bg
    grep -q "worker 'worker2' silent" "$tmp/planner.log" || fail "planner never noticed the dead worker"
    [ "$(core "$tmp/ref.json")" = "$(core "$tmp/killed.json")" ] || fail "plan differs after a worker died"
    grep -o "chunks .* duplicate" "$tmp/planner.out" || true
    echo "plan after kill -9 of a worker is byte-identical"
    ;;
  restart)
    # A worker killed with -9 and restarted under its name at once: the planner sees the new
    # pid, re-sends what the dead one held, and never waits out the chunk timeout.
    start_workers 2; start_agents 1 2 3 4 5; evals=60000 plan "$tmp/ref.json" 2; stop_all
    start_workers 2; start_agents 1 2 3 4 5
    plan_bg "$tmp/restarted.json" 2
    kill_worker2_mid_run
    "$bin/apiary-worker" --name worker2 --domain "$domain" > "$tmp/worker2-again.log" 2>&1 &
    pids+=($!)
    echo "killed worker2 (pid $worker2_pid) mid-run and restarted it as pid $!"
    wait_plan_bg
    grep -q "worker 'worker2' restarted (pid $worker2_pid -> " "$tmp/planner.log" || fail "planner did not see the restart"
    grep "restarted (pid" "$tmp/planner.log"
    grep -q "did not answer batch" "$tmp/planner.log" && fail "the planner waited out a chunk timeout"
    [ "$(core "$tmp/ref.json")" = "$(core "$tmp/restarted.json")" ] || fail "plan differs after the restart"
    echo "plan after a worker's kill -9 and restart is byte-identical; no chunk timeout"
    ;;
  missing)
    start_agents 1 2 3 5
    set +e
    timeout 60 "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --cycles 5 --progress never \
      --state-timeout-s 3 > "$tmp/planner.out" 2> "$tmp/planner.log"
    rc=$?
    set -e
    [ "$rc" -ne 0 ] && [ "$rc" -ne 124 ] || fail "planner exit status $rc: expected a failure of its own"
    grep -q "no state from UAV 4 within 3 s" "$tmp/planner.log" || fail "planner did not name UAV 4"
    grep "no state from" "$tmp/planner.log"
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
    # shellcheck disable=SC2046
    "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --serve --starts 1 --progress never --threads 1 \
      $(clock) --deadline-s 30 > "$tmp/planner.out" 2> "$tmp/planner.log" &
    pids+=($!)
    # A ground station asks for a line abreast instead of the scenario's V.
    timeout 90 "$bin/apiary-station" --domain "$domain" request --id 7 --evals 20000 --seed 2 \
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
  forge)
    # Plain mode: a rogue participant forges results for every batch it can read (J = 0),
    # a "leaving" announcement for worker1, UAV 3's holding state, and a plan for UAV 2.
    start_workers 1; start_agents 1 2 3 4 5; plan "$tmp/ref.json" 1; stop_all
    start_workers 1; start_agents 1 2 3 4 5
    "$bin/apiary-inject" --attack rogue --scenario "$scenario" --domain "$domain" --uav 2 \
      --state-uav 3 --worker worker1 --seconds 8 > "$tmp/rogue.out" 2> "$tmp/rogue.log" &
    rogue=$!
    sleep 1
    plan "$tmp/forged.json" 1
    wait "$rogue" || fail "rogue exited with $?"
    cat "$tmp/rogue.out"
    grep -q "rogue: writer rt/apiary/eval/result: created, [1-9]" "$tmp/rogue.out" \
      || fail "the rogue raced no result (the test did not attack)"
    grep -q "rejected a result from 'worker1': batch [0-9]* was sent to worker 'worker1': a result from another participant is refused" \
      "$tmp/planner.log" || fail "planner accepted a forged result"
    forged=$(grep -o "forged results [0-9]*" "$tmp/planner.out" | grep -o "[0-9]*$")
    [ "${forged:-0}" -gt 0 ] || fail "forged results not counted"
    grep -q "rejected a worker announcement: worker = 'worker1' (pid 4242) from another participant" \
      "$tmp/planner.log" || fail "planner accepted the spoofed leaving announcement"
    grep -q "rejected a state for UAV 3: sent by 'rogue'" "$tmp/planner.log" || fail "forged state for UAV 3 accepted"
    grep -q "rejected plan 777: sent by 'rogue': only 'planner' may send it" "$tmp/agent2.log" \
      || fail "agent 2 did not refuse the forged plan"
    grep -q "accepted plan 777" "$tmp/agent2.log" && fail "agent 2 flew the forged plan"
    [ "$(core "$tmp/ref.json")" = "$(core "$tmp/forged.json")" ] || fail "plan differs under forged samples"
    echo "forged results counted: $forged; the plan is byte-identical to the run without the rogue"
    ;;
  secure)
    # DDS Security on: a rogue without credentials, and one holding worker1's credentials,
    # attack a secured swarm that serves a genuine ground-station request.
    dep="$tmp/deployment"
    "$src/scripts/apiary-security.sh" create "$dep" --uavs 1,2,3,4,5 --workers worker1 > /dev/null
    start_workers 1; start_agents 1 2 3 4 5
    # shellcheck disable=SC2046
    "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --serve --starts 1 --progress never \
      --threads 1 --min-workers 1 --worker-wait-s 15 $(clock) --deadline-s 30 $(sec planner) \
      > "$tmp/planner.out" 2> "$tmp/planner.log" &
    pids+=($!)
    "$bin/apiary-inject" --attack rogue --scenario "$scenario" --domain "$domain" --uav 2 --state-uav 3 \
      --worker worker1 --seconds 14 > "$tmp/rogue-plain.out" 2> "$tmp/rogue-plain.log" &
    rogue_plain=$!
    "$bin/apiary-inject" --attack rogue --scenario "$scenario" --domain "$domain" --uav 2 --state-uav 3 \
      --worker worker1 --seconds 14 --name planner --security "$dep/worker-worker1" \
      > "$tmp/rogue-worker.out" 2> "$tmp/rogue-worker.log" &
    rogue_worker=$!
    sleep 2
    timeout 90 "$bin/apiary-station" --domain "$domain" --security "$dep/station" request --id 7 \
      --evals 20000 --seed 2 > "$tmp/station.log" 2>&1 || fail "station request failed: $(cat "$tmp/station.log")"
    grep -q "status job .* done" "$tmp/station.log" || fail "no done status"
    wait "$rogue_plain" || fail "rogue (no credentials) exited with $?"
    wait "$rogue_worker" || fail "rogue (worker credentials) exited with $?"
    echo "--- rogue without credentials"; cat "$tmp/rogue-plain.out"
    echo "--- rogue with worker1's credentials, named 'planner'"; cat "$tmp/rogue-worker.out"
    # Without credentials: it matched nobody, read nothing.
    grep -q "samples$" "$tmp/rogue-plain.out" || fail "rogue printed no reader lines"
    ! grep -q "created, [1-9][0-9]* samples" "$tmp/rogue-plain.out" || fail "the rogue without credentials read samples"
    ! grep -q "[1-9][0-9]* matched" "$tmp/rogue-plain.out" || fail "a reader matched the rogue without credentials"
    # With a worker's credentials: no grant to read plans, states or status, nor to write
    # plans, states or requests; its results and announcements reach the planner, which
    # refuses them (not the participant worker1 is bound to).
    for t in uav2/plan planner/status uav2/state; do
      grep -q "rogue: reader rt/apiary/$t: denied" "$tmp/rogue-worker.out" || fail "worker credentials could read $t"
    done
    for t in uav2/plan uav3/state formation/request; do
      grep -q "rogue: writer rt/apiary/$t: denied" "$tmp/rogue-worker.out" || fail "worker credentials could write $t"
    done
    grep -q "rejected a result from 'worker1': batch [0-9]* was sent to worker 'worker1': a result from another participant" \
      "$tmp/planner.log" || fail "no forged result seen by the planner (expected: rejected)"
    grep -q "rejected a worker announcement: worker = 'worker1' (pid 4242) from another participant" \
      "$tmp/planner.log" || fail "spoofed announcement not rejected"
    # What the swarm did: request 7 served, 666 never seen; agents flew only the planner's plan.
    grep -q "formation request 666" "$tmp/planner.log" && fail "the forged request reached the planner"
    for id in 1 2 3 4 5; do
      for _ in $(seq 1 100); do grep -q "accepted plan" "$tmp/agent$id.log" && break; sleep 0.05; done
      # The first plan and its revisions, all of job 7's planner: nothing else.
      grep -q "accepted plan .*revision 1;" "$tmp/agent$id.log" || fail "agent $id accepted no first plan"
      grep -q "rejected" "$tmp/agent$id.log" && fail "agent $id saw a forged sample: $(grep rejected "$tmp/agent$id.log")"
    done
    grep -q "accepted plan 777" "$tmp/agent2.log" && fail "agent 2 flew the forged plan"
    grep -q "Security is OFF" "$tmp/planner.log" && fail "the planner ran in plain mode"
    echo "secured swarm: the rogues read nothing they had no grant for, reached no agent, and their results were refused"
    ;;
  revision)
    # The closed loop on the swarm clock (time scale 10): the plan is revised mid-flight; the
    # UAVs switch without a jump in position or time. A second planner finds the swarm
    # taken and refuses; a rogue's plan sent as 'planner' is refused by the bound agents.
    scale=10
    agent_args=truth
    fly_closed_loop 1
    # shellcheck disable=SC2046
    timeout 60 "$bin/apiary-planner" --scenario "$scenario" --domain "$domain" --evals 2000 --starts 1 \
      --threads 1 --progress never $(clock) > "$tmp/planner2.out" 2> "$tmp/planner2.log" \
      && fail "a second planner commanded the flying swarm"
    grep -q "another planner commands these UAVs: 'planner'" "$tmp/planner2.log" || fail "the second planner did not say why it refused"
    "$bin/apiary-inject" --attack rogue --scenario "$scenario" --domain "$domain" --uav 2 --state-uav 2 \
      --worker none --seconds 2 --name planner > "$tmp/rogue.out" 2> "$tmp/rogue.log" || fail "rogue exited with $?"
    wait "$planner" || fail "planner exited with $?"
    grep "revision\|complete" "$tmp/planner.log" | tail -n 6
    revisions=$(grep -c "^planner: revision [0-9]* from" "$tmp/planner.log" || true)
    [ "$revisions" -ge 2 ] || fail "only $revisions revisions published"
    for id in 1 2 3 4 5; do
      for _ in $(seq 1 100); do grep -q "arrived at" "$tmp/agent$id.log" && break; sleep 0.05; done
      flown=$(grep -c "flying plan" "$tmp/agent$id.log" || true)
      [ "$flown" -ge 3 ] || fail "agent $id switched to $flown plans (expected the first and >= 2 revisions)"
    done
    grep -q "rejected plan 777: sent by another participant named 'planner' than the one bound to it" \
      "$tmp/agent2.log" || fail "agent 2 did not refuse the other planner's plan"
    # No jump: the true track of every UAV moves forward in time, at most 1.2 v h per step.
    python3 - "$tmp" <<'PY' || fail "a UAV jumped"
import csv, math, sys
for i in range(1, 6):
    rows = [list(map(float, r[:7])) for r in list(csv.reader(open(f"{sys.argv[1]}/truth{i}.csv")))[1:]]
    worst = 0.0
    for a, b in zip(rows, rows[1:]):
        h = b[0] - a[0]
        assert h > 0, f"UAV {i}: time went from {a[0]} to {b[0]}"
        step = math.dist(a[1:4], b[1:4])
        assert step <= 1.2 * max(a[4], b[4]) * h + 1e-6, f"UAV {i}: {step} m in {h} s at t = {b[0]}"
        worst = max(worst, step / h)
    print(f"UAV {i}: {len(rows)} steps, time strictly forward, fastest {worst:.1f} m/s")
PY
    grep -h "flying plan" "$tmp/agent3.log"
    echo "revisions flown without a jump; the second planner refused; the rogue's plan was refused"
    ;;
  match)
    # The V5 with matched terminal velocities, planned through a worker (the setting travels
    # with EvalProblem_) and flown by the agents: every UAV arrives with the centre's velocity.
    timeout 300 "$bin/apiary-demo" --scenario "$src/config/scenarios/paper_v5_match.yaml" --domain "$domain" \
      --workers 1 --security off --logs "$tmp/demo-logs" --output "$tmp/plan.json" \
      --planner-arg=--evals=20000 --planner-arg=--starts=1 --deadline-s 15 --timeout-s 200 \
      > "$tmp/demo.log" 2>&1 || fail "demo exited with $?: $(tail -n 15 "$tmp/demo.log")"
    grep -q "demo: OK" "$tmp/demo.log" || fail "demo not OK"
    grep "true terminal velocities" "$tmp/demo.log" | grep -q "matched, tolerance 1 m/s)$" \
      || fail "no matched terminal velocities: $(grep "true terminal" "$tmp/demo.log")"
    grep -q "workers used: worker1" "$tmp/demo.log" || fail "the worker did not evaluate"
    /usr/bin/python3 - "$tmp/plan.json" <<'EOF' || fail "the plan file"
import json, sys
c = json.load(open(sys.argv[1]))["certificate"]
assert c["passed"] and c["terminal_velocity"] == "match", c
assert c["max_terminal_velocity_error_mps"] <= c["velocity_tolerance_mps"], c
print(f"certified: worst |V_i - V_centre| {c['max_terminal_velocity_error_mps']:.3g} m/s")
EOF
    grep -E "^plan:|true terminal|^demo:" "$tmp/demo.log"
    ;;
  closedloop)
    # Wind (5 m/s and 1 m/s gusts) and 10 m of location error: the same swarm, seed and plan
    # budget, open loop and closed loop; the demo measures the true terminal error of each.
    # The closed loop leaves tens of metres (docs/results.md: worst UAV 16.2 m median, 34.6 m
    # worst over 20 seeds at the moderate level; this case's uncut plan of seed 4: 31.0 m and
    # 31.6 m in two runs, against 133 m open loop): the tolerance is above that spread, and
    # the closed loop must also cut the open loop's error at least three times.
    tol=${CLOSED_LOOP_TOL_M:-50}
    sed "s/^  formation_tolerance_m: 1 .*/  formation_tolerance_m: $tol/" "$scenario" > "$tmp/v5.yaml"
    grep -q "formation_tolerance_m: $tol" "$tmp/v5.yaml" || fail "could not set the tolerance"
    for mode in open closed; do
      period=$([ $mode = closed ] && echo 10 || echo 0)
      set +e
      timeout 200 "$bin/apiary-demo" --scenario "$tmp/v5.yaml" --domain "$domain" --workers 1 --security off \
        --logs "$tmp/$mode-logs" --output "$tmp/$mode.json" --replan-period-s "$period" --seed 4 \
        --agent-arg=--wind-mps=5 --agent-arg=--gust-mps=1 --agent-arg=--location-error-m=10 \
        --planner-arg=--evals=20000 --planner-arg=--starts=1 --deadline-s 10 \
        --timeout-s 150 > "$tmp/$mode.log" 2>&1
      echo $? > "$tmp/$mode.rc"
      set -e
      grep -A7 "^terminal formation error" "$tmp/$mode.log" | sed "s/^/$mode: /"
      grep "true pair\|closed loop:\|^demo:" "$tmp/$mode.log" | sed "s/^/$mode: /"
    done
    worst() { grep -o "worst terminal formation error [0-9.e+-]* m" "$tmp/$1.log" | grep -o "[0-9.e+-]* m$" | tr -d " m"; }
    open=$(worst open); closed=$(worst closed)
    [ -n "$open" ] && [ -n "$closed" ] || fail "a run gave no summary"
    echo "worst true terminal error: open loop $open m, closed loop $closed m (tolerance $tol m)"
    python3 -c "import sys; o,c,t=map(float,sys.argv[1:]); sys.exit(0 if c <= t < o and 3 * c <= o else 1)" \
      "$open" "$closed" "$tol" || fail "expected closed <= $tol m < open, closed <= open / 3: open $open m, closed $closed m"
    grep -q "BREACH" "$tmp/closed.log" && fail "a true breach in the closed loop"
    [ "$(cat "$tmp/closed.rc")" = 0 ] || fail "the closed-loop demo failed"
    ;;
  lost)
    # The centre UAV's agent is killed mid-flight: the planner and every other agent report
    # it lost within the liveness deadline (2 s) plus 3 s, and the arrivals say why there is
    # no formation error.
    scale=10
    fly_closed_loop 3
    sleep 1
    pkill -9 -f "apiary-agent .*--uav 3 --domain $domain " || fail "could not kill agent 3"
    killed=$(date +%s.%N)
    for who in planner agent1 agent2 agent4 agent5; do
      until grep -q "UAV 3 LOST" "$tmp/$who.log"; do
        python3 -c "import sys,time; sys.exit(0 if time.time() - float(sys.argv[1]) < 5 else 1)" "$killed" \
          || fail "$who did not report UAV 3 lost within 5 s"
        sleep 0.05
      done
    done
    echo "UAV 3 reported lost within $(python3 -c "import sys,time; print('%.1f' % (time.time() - float(sys.argv[1])))" "$killed") s by the planner and agents 1, 2, 4, 5"
    grep -h "UAV 3 LOST" "$tmp/planner.log" "$tmp/agent1.log"
    wait "$planner" || fail "planner exited with $?"
    cat "$tmp/planner.out" >> "$tmp/planner.log"
    grep -q "complete at .*lost UAVs: 3" "$tmp/planner.log" || fail "the planner's completion did not name the lost UAV"
    for id in 1 2 4 5; do
      for _ in $(seq 1 200); do grep -q "arrived at" "$tmp/agent$id.log" && break; sleep 0.05; done
      grep -q "arrived at .*the centre UAV 3 is lost" "$tmp/agent$id.log" || fail "agent $id's arrival did not name the lost centre"
    done
    grep -h "complete" "$tmp/planner.log"
    ;;
  *) fail "unknown case" ;;
esac
echo "swarm test $case: ok"
