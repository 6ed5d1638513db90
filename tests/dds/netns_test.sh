#!/usr/bin/env bash
# Apiary on "several hosts" made of Linux network namespaces. Usage: netns_test.sh BIN_DIR SRC_DIR DOMAIN
# Hosts planner, w1, w2, w3, agents and ds (the Discovery Server) each have one veth to a bridge
# in a "switch" namespace; nothing is connected to the root namespace or a real interface. Every
# host also gets its own /dev/shm (tmpfs) and hostname, so only the veths can carry DDS data
# between hosts. Exit 0: pass, 1: fail, 77: namespaces cannot be made (ctest SKIP_RETURN_CODE).
# SHARED_SHM=1 (experiment only) keeps the root /dev/shm in every host; KEEP_TMP=1 keeps the logs.
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: $0 BIN_DIR SRC_DIR DOMAIN" >&2; exit 2; }
bin=$(cd "$1" && pwd); src=$(cd "$2" && pwd); domain=$3
scenario=$src/config/scenarios/paper_v5.yaml
net=(--network default --domain "$domain" --qos "$src/config/dds/apiary_qos.xml")
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" = 0 ] || skip "not root: network namespaces need CAP_SYS_ADMIN"
for c in ip unshare nsenter timeout python3 fast-discovery-server; do
  command -v "$c" > /dev/null || skip "'$c' not found"
done
pfx=apy$$                                   # unique per run: parallel runs do not collide
tmp=$(mktemp -d /tmp/apiary-netns.XXXXXX)
subnet=10.231.0                             # private; exists only on this run's bridge
declare -A addr=([ds]=2 [planner]=10 [w1]=11 [w2]=12 [w3]=13 [agents]=20) holder=() wpid=() rx0=() rxk=() got=()
made=() run=setup t_start=$(date +%s) sniff_pid=
# Watchdog: the whole script ends within 230 s whatever hangs (TERM -> trap -> cleanup).
( sleep 230 & s=$!; trap 'kill $s; exit 0' TERM; wait $s; echo "FAIL: watchdog: 230 s"; kill -TERM $$ ) &
watchdog=$!

cleanup() {
  local rc=$? ns
  trap - EXIT INT TERM
  kill -TERM "$watchdog" 2>/dev/null || true
  exec 2> /dev/null                        # no "Killed" job reports from here on
  # Every other process this script started lives in one of its namespaces: kill them by pid.
  for ns in "${made[@]}"; do ip netns pids "$ns" | xargs -r kill -KILL || true; done
  wait || true
  # Deleting a namespace destroys its veth end and so the peer; sw's goes with the bridge.
  for ns in "${made[@]}"; do ip netns del "$ns" || true; done
  [ -n "${KEEP_TMP:-}" ] && echo "logs kept in $tmp" || rm -rf "$tmp"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
fail() { echo "FAIL ($run): $*"; for f in "$tmp/$run"-*.log; do [ -e "$f" ] && echo "--- $f" && tail -n 6 "$f"; done; exit 1; }
now() { date +%s.%N; }
since() { python3 -c "import sys,time; print('%.2f' % (time.time() - float(sys.argv[1])))" "$1"; }
wait_for() { timeout "$1" sh -c 'until grep -q "$1" "$0" 2>/dev/null; do sleep 0.05; done' "$2" "$3"; }
json() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print($2)" "$tmp/$1.json"; }

# ---- topology --------------------------------------------------------------------------------
mkns() { ip netns add "$1" 2> "$tmp/netns.err" || skip "ip netns add: $(cat "$tmp/netns.err")"; made+=("$1"); }
mkns "$pfx-sw"
# No IGMP querier on this LAN: without snooping the bridge simply floods multicast.
ip -n "$pfx-sw" link add br0 type bridge mcast_snooping 0 || skip "cannot create a bridge"
ip -n "$pfx-sw" link set br0 up
host() {  # host NAME: namespace, veth to the bridge, address, and the host's holder process
  local h=$1 ns=$pfx-$1
  mkns "$ns"
  ip -n "$ns" link set lo up
  # Both veth ends are created directly in their namespaces, never in the root namespace.
  ip link add eth0 netns "$ns" type veth peer name "$h" netns "$pfx-sw" || skip "cannot create a veth pair"
  ip -n "$ns" addr add "$subnet.${addr[$h]}/24" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$pfx-sw" link set "$h" master br0 up
  # The holder (a sleep) owns the host's mount namespace, with a private tmpfs on /dev/shm, and
  # its UTS namespace (hostname). spawn/on run every process of the host in both (nsenter -t):
  # all processes of one host share one /dev/shm, like a real host; no two hosts do.
  ip netns exec "$ns" unshare -m -u sh -c 'hostname "$0" &&
    { [ -n "$2" ] || mount -t tmpfs -o size=128m apiary-shm /dev/shm; } && touch "$1" && exec sleep 3600' \
    "$h" "$tmp/$h.up" "${SHARED_SHM:-}" 2> "$tmp/$h.err" &
  holder[$h]=$!
  disown  # killed by cleanup; no "Killed" job report
  timeout 5 sh -c 'until [ -e "$0" ]; do sleep 0.02; done' "$tmp/$h.up" \
    || skip "unshare -m -u or mounting a tmpfs in $ns failed: $(cat "$tmp/$h.err")"
}
on() { local h=$1; shift; nsenter -t "${holder[$h]}" -m -u -n -- "$@"; }
# spawn LOG HOST CMD...: CMD in the background on HOST; $last is CMD's pid (nsenter execs it).
spawn() { local log=$1 h=$2; shift 2; nsenter -t "${holder[$h]}" -m -u -n -- "$@" > "$log" 2>&1 & last=$!; }
stop() {  # stop PID...: SIGTERM, up to 10 s each to exit cleanly, then SIGKILL
  local p; kill -TERM "$@" 2>/dev/null || true
  for p; do timeout 10 tail --pid="$p" -f /dev/null || kill -KILL "$p" 2>/dev/null || true; done
  wait "$@" 2>/dev/null || true
}
multicast() {  # multicast on|off: the route that multicast discovery needs, and the links' flag
  for h in "${!addr[@]}"; do
    ip -n "$pfx-$h" link set eth0 multicast "$1"
    if [ "$1" = on ]; then ip -n "$pfx-$h" route replace 224.0.0.0/4 dev eth0
    else ip -n "$pfx-$h" route del 224.0.0.0/4 dev eth0 2>/dev/null || true; fi
  done
}
rx() { ip netns exec "$pfx-$1" cat /sys/class/net/eth0/statistics/rx_bytes; }
for h in "${!addr[@]}"; do host "$h"; done

# A second witness on the switch: IPv4/UDP bytes per source -> destination host (IP fragments
# included) and the RTPS GUID prefixes each host sends, from an AF_PACKET socket in sw.
cat > "$tmp/sniff.py" <<'PY'
import collections, signal, socket, sys
names = dict(a.split("=") for a in sys.argv[1:])
s = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(0x0003))
pairs, guids = collections.Counter(), collections.defaultdict(set)
def done(*_):
    for (a, b), n in sorted(pairs.items()): print(f"udp {names.get(a, a)} -> {names.get(b, b)}: {n} bytes")
    for a, g in sorted(guids.items()):
        print(f"rtps host id of {names.get(a, a)}: {' '.join(sorted({x[5:9] for x in g}))} ({len(g)} participants)")
    sys.exit(0)
signal.signal(signal.SIGTERM, done)
while True:
    p, addr = s.recvfrom(65535)   # each frame once, as it enters the switch from a host's veth
    if addr[0] == "br0" or addr[2] == socket.PACKET_OUTGOING or p[12:14] != b"\x08\x00" or p[23] != 17:
        continue
    src, dst = socket.inet_ntoa(p[26:30]), socket.inet_ntoa(p[30:34])
    pairs[(src, dst)] += int.from_bytes(p[16:18], "big")
    u = 14 + (p[14] & 15) * 4 + 8
    if int.from_bytes(p[20:22], "big") & 0x1FFF == 0 and p[u:u + 4] == b"RTPS":  # first fragment
        guids[src].add(p[u + 8:u + 20].hex(".", 2))   # vendor.hostid.pid.pid.participant
PY
sniff_start() {
  local h m=()
  for h in "${!addr[@]}"; do m+=("$subnet.${addr[$h]}=$h"); done
  ip netns exec "$pfx-sw" python3 "$tmp/sniff.py" "${m[@]}" > "$tmp/$run.sniff" 2>&1 & sniff_pid=$!
}

# ---- the swarm (as tests/dds/swarm_test.sh, with --network default) ---------------------------
scale=40
# 5 agents on one swarm clock whose epoch is 1 s ahead. --rate-hz 2: the default 10 states per
# simulated s is 400 per wall s at time scale 40, and 5 such agents took ~0.8 of this 2-core
# machine's cores away from the planner and the workers.
start_agents() {
  epoch=$(python3 -c "import time; print('%.3f' % (time.time() + 1))")
  for id in 1 2 3 4 5; do
    spawn "$tmp/$run-agent$id.log" agents "$bin/apiary-agent" --scenario "$scenario" --uav "$id" "${net[@]}" \
      --max-wall-s 90 --sim-epoch "$epoch" --time-scale "$scale" --start-sim-s 0 --exit-after-arrival --rate-hz 2
    agent_pids+=("$last")
  done
}
start_worker() { spawn "$tmp/$run-$2.log" "$1" "$bin/apiary-worker" --name "$2" "${net[@]}"; wpid[$2]=$last; }
plan_bg() {  # plan_bg WORKERS EVALS START_WALL_S: the planner in the background ($planner_job)
  t_planner=$(now)
  ( set +e; timeout 100 nsenter -t "${holder[planner]}" -m -u -n -- "$bin/apiary-planner" \
      --scenario "$scenario" "${net[@]}" --evals "$2" --starts "${starts:-4}" --seed 3 --threads 1 --progress never \
      --min-workers "$1" --worker-wait-s 20 --output "$tmp/$run.json" --sim-epoch "$epoch" \
      --time-scale "$scale" --start-at-s $(( $3 * scale )) --follow false --replan-period-s 0 \
      > "$tmp/$run-planner.out" 2> "$tmp/$run-planner.log"; echo $? > "$tmp/$run.rc" ) &
  planner_job=$!
}
# start_swarm RUN WORKER_HOSTS...: a worker per host (named as the host), 5 agents, the planner
start_swarm() {
  run=$1; shift
  agent_pids=(); local h x
  sniff_start
  for h in "$@"; do rx0[$h]=$(rx "$h"); start_worker "$h" "$h"; done
  start_agents
  plan_bg $# "${evals:-80000}" "${start_wall:-22}"
  for h in "$@"; do
    wait_for 25 "$tmp/$run-$h.log" "holds job" || fail "worker $h never got the job"
    echo "$run: worker $h holds the job $(since "$t_planner") s after the planner started"
  done
  wait_for 25 "$tmp/$run-planner.log" "worker(s) ready" || fail "the search never started"
  "${on_search:-true}"                    # (dskill: kill the server now, before the prints)
  # "(in X s)": the plan's start is X s after the planner had every UAV's state.
  x=$(grep -o "(in [0-9.]* s)" "$tmp/$run-planner.log" | grep -o "[0-9.]*")
  echo "$run: planner had the 5 UAVs' states $(python3 -c "import sys; e,w,x,t=map(float,sys.argv[1:]); \
print('%.2f' % (e+w-x-t))" "$epoch" "${start_wall:-22}" "$x" "$t_planner") s and started the search with\
 $(grep -o "[0-9]* worker(s) ready" "$tmp/$run-planner.log") $(since "$t_planner") s after it started"
}
wait_plan() {  # the plan is published with its certificate passed
  wait "$planner_job" || true
  cat "$tmp/$run-planner.out" >> "$tmp/$run-planner.log"
  [ "$(cat "$tmp/$run.rc")" = 0 ] || fail "planner exited with $(cat "$tmp/$run.rc")"
  grep -q "certificate passed, formation error" "$tmp/$run-planner.out" || fail "no plan with a passed certificate"
}
check_used() {  # check_used NAME...: the planner's summary names every worker
  local used; used=$(grep -o "workers used: .*" "$tmp/$run-planner.out" | tail -n 1)
  for w in "$@"; do [[ ",${used#workers used: }," == *",$w,"* ]] || fail "'$w' not in '$used'"; done
  echo "$run: $used"
}
check_arrivals() {  # every agent flew the plan, reports its arrival and exits
  for id in 1 2 3 4 5; do wait_for 60 "$tmp/$run-agent$id.log" "arrived at" || fail "agent $id never arrived"; done
  wait "${agent_pids[@]}" 2>/dev/null || true
  echo "$run: $(grep -h "arrived at" "$tmp/$run"-agent*.log | wc -l) of 5 agents arrived: $(grep -h "arrived at" \
    "$tmp/$run-agent3.log" | cut -d, -f2)"
}
# The batches crossed the veths: the workers' eth0 received more bytes than the candidates of
# every evaluation (D doubles each; no chunk evaluated in the planner), each a fair part.
check_bytes() {
  local d n h sum=0 payload
  d=$(grep -o "(D = [0-9]*)" "$tmp/$run-planner.log" | grep -o "[0-9]*" | head -n 1)
  n=$(json "$run" "d['evaluations']"); payload=$(( n * d * 8 ))
  grep -q "chunks [0-9]* to workers, 0 local" "$tmp/$run-planner.out" || fail "chunks evaluated in the planner"
  for h in "$@"; do
    got[$h]=$(( $(rx "$h") - rx0[$h] )); sum=$(( sum + got[$h] ))
    echo "$run: $h eth0 received ${got[$h]} bytes; its /dev/shm holds $(on "$h" sh -c 'ls /dev/shm | wc -l') files"
    [ "${got[$h]}" -gt $(( payload / (4 * $#) )) ] || fail "$h received too little for its batches"
  done
  [ "$sum" -gt "$payload" ] || fail "workers received $sum bytes < $payload bytes of candidates"
  echo "$run: workers' eth0 received $sum bytes > $payload bytes of candidates ($n evaluations x D = $d doubles)"
  stop "$sniff_pid"
  grep "udp planner -> w\|host id" "$tmp/$run.sniff" | sed "s/^/$run: switch saw /" || echo "$run: no sniffer output"
}
eps() { json "$run" "'%s: %d evaluations in %.2f s: %.0f evaluations/s' % ('$run', d['evaluations'], d['wall_s'], \
d['evaluations'] / d['wall_s'])" | tee -a "$tmp/eps"; }
finish_swarm() { wait_plan; check_used "$@"; check_arrivals; check_bytes "$@"; stop "${wpid[@]}"; wpid=(); eps; }

echo "== 1. multicast (SIMPLE) discovery"
multicast on
start_swarm mc2 w1 w2; finish_swarm w1 w2
start_swarm mc1 w1; finish_swarm w1

echo "== 2. Discovery Server, multicast off"
multicast off
ds_ip=$subnet.${addr[ds]}
spawn "$tmp/ds.log" ds fast-discovery-server -i 0 -l "$ds_ip" -p 11811   # the server itself, no wrapper
ds_pid=$last
wait_for 10 "$tmp/ds.log" "Server is running" || fail "the discovery server did not start"
export ROS_DISCOVERY_SERVER=$ds_ip:11811   # every process below inherits it through nsenter
start_swarm ds2 w1 w2; finish_swarm w1 w2
grep -q -- "-> 2[23][0-9]\." "$tmp/ds2.sniff" && fail "multicast on the switch with multicast off"
echo "ds2: the switch saw no multicast packet"

echo "== 3. the Discovery Server killed mid-run"
# 160,000 evaluations: the search goes on for several seconds after the kill (0.5 s into it),
# past the 6 s participant lease of config/dds/apiary_qos.xml.
kill_ds() {
  sleep 0.5
  { kill -KILL "$ds_pid"; wait "$ds_pid"; } 2>/dev/null || true
  t_kill=$(now); rxk[w1]=$(rx w1); rxk[w2]=$(rx w2)
}
evals=160000 start_wall=40 on_search=kill_ds start_swarm dskill w1 w2
echo "dskill: SIGKILLed fast-discovery-server (pid $ds_pid) during the search"
start_worker w3 w3                        # a new host's worker, started after the kill
wait_plan
echo "dskill: the plan was published $(since "$t_kill") s after the kill"
for h in w1 w2; do  # batches still reach the matched workers after the kill
  after=$(( $(rx "$h") - rxk[$h] ))
  echo "dskill: $h eth0 received $after bytes after the kill, $(( 100 * after / ($(rx "$h") - rx0[$h]) ))% of the run's"
  [ "$after" -gt 1000000 ] || fail "$h got no batches after the kill"
done
grep "evaluations in\|silent for\|did not answer\|restarted (pid" "$tmp/$run-planner.log" | sed "s/^/dskill: /"
check_used w1 w2
grep -q "holds job" "$tmp/$run-w3.log" && fail "w3 joined with the discovery server dead (unexpected)"
echo "dskill: w3, started after the kill, never got the job in $(since "$t_kill") s (not discovered)"
check_arrivals
stop "$sniff_pid" "${wpid[@]}"
echo "dskill: with the server dead, the matched workers kept evaluating, the plan reached the agents, they arrived"

echo "== evaluations per second (planner's evaluations / search wall time)"; cat "$tmp/eps"
echo "netns test: ok ($(( $(date +%s) - t_start )) s)"
