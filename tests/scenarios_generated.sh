#!/usr/bin/env bash
# scripts/make_scenarios.py must write exactly the large-swarm scenarios that are shipped.
set -euo pipefail
src=$1
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
python3 "$src/scripts/make_scenarios.py" "$out" >/dev/null
n=0
for f in "$out"/*.yaml; do
  name=$(basename "$f")
  if ! cmp -s "$f" "$src/config/scenarios/$name"; then
    echo "scenarios_generated: config/scenarios/$name differs from what scripts/make_scenarios.py writes" >&2
    diff "$f" "$src/config/scenarios/$name" | head -20 >&2 || true
    exit 1
  fi
  n=$((n + 1))
done
[ "$n" -ge 4 ] || { echo "scenarios_generated: only $n scenarios written" >&2; exit 1; }
echo "scenarios_generated: $n scenarios reproduced byte for byte"
