#!/bin/bash
# Round-trip latency: for each mode (shm = SHM transport, data sharing off; ds = data sharing on
# with loans; udp = UDPv4 loopback only) and reply style (listener, waitset), REPS runs of
# N ping-pongs of a 9.7 KB PlainBatch_ sample. One pair of processes at a time.
# Usage: scripts/run_latency.sh [N=2000] [REPS=3] [DOMAIN=60]   -> results/latency.txt
# REPRO_NO_DEFAULT_UNICAST=1 in the environment: leave default_unicast_locator_list empty (Apiary
# sets it to UDPv4 127.0.0.1, which makes user data go over UDP even with the SHM transport).
# Each line also gives the host-wide UDP InDatagrams delta during the ping run.
cd "$(dirname "$0")/.." || exit 1
N=${1:-2000}; REPS=${2:-3}; DOMAIN=${3:-60}
B=build/pingpong
mkdir -p results
for rep in $(seq 1 "$REPS"); do
  for mode in shm ds udp; do
    for reply in listener waitset; do
      $B --role pong --mode $mode --reply $reply --domain "$DOMAIN" --secs 40 > results/pong_last.log 2>&1 &
      PONG=$!
      sleep 0.1
      U0=$(awk '/^Udp:/{if(++n==2) print $2}' /proc/net/snmp)
      R=$(timeout 45 $B --role ping --mode $mode --reply $reply --domain "$DOMAIN" --n "$N" 2>&1 | grep -E 'LAT|ERROR')
      U1=$(awk '/^Udp:/{if(++n==2) print $2}' /proc/net/snmp)
      echo "rep=$rep no_default_unicast=${REPRO_NO_DEFAULT_UNICAST:-0} load=$(cut -d' ' -f1 /proc/loadavg) $R udp_in_datagrams=$((U1-U0))" | tee -a results/latency.txt
      wait $PONG
    done
  done
done
