#!/usr/bin/env bash
# `apiary reproduce table2 --quick`: the outputs exist, parse, and have the expected shape.
set -euo pipefail
apiary=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$apiary" reproduce table2 --quick --out "$tmp" --progress never > "$tmp/out.txt"
grep -q "Table 2 (D = 30, 4 runs" "$tmp/out.txt"
/usr/bin/python3 - "$tmp/table2.json" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
rows = d["rows"]
assert [(r["function"], r["algorithm"]) for r in rows] == [
    ("ackley", "abc"), ("ackley", "mabc"), ("schwefel", "abc"), ("schwefel", "mabc")], rows
for r in rows:
    assert r["cycles"] == [10, 30, 50]
    assert len(r["runs"]) == 4 and all(len(x) == 3 for x in r["runs"])
    assert all(math.isfinite(v) for v in r["mean"] + r["std"])
    assert r["mean"][0] >= r["mean"][1] >= r["mean"][2]   # best-so-far never rises
print("table2 --quick: shape ok")
PY
