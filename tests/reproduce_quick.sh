#!/usr/bin/env bash
# `apiary reproduce all --quick`: every experiment runs end to end, its outputs exist, parse
# and have the expected shape, its figures are drawn (a plotting failure fails the command),
# the result does not depend on --jobs, and at quick scale the modified ABC's mean on
# Ackley is not worse than the basic ABC's (100 runs, seeds 1-100, 50 cycles).
set -euo pipefail
apiary=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

"$apiary" reproduce all --quick --out "$tmp/all" --progress never > "$tmp/out.txt"
grep -q "Table 2 (D = 30, 100 runs" "$tmp/out.txt"
grep -q "Figure 5: the V5, five algorithms: 3 runs" "$tmp/out.txt"
grep -q "| mabc |" "$tmp/out.txt"

# The same experiment on one thread: the same numbers.
"$apiary" reproduce fig5 --quick --jobs 1 --no-plot --out "$tmp/one" --progress never > /dev/null

/usr/bin/python3 - "$tmp/all" "$tmp/one" <<'PY'
import json, math, os, sys
out, one = sys.argv[1], sys.argv[2]

def load(name, d=out):
    return json.load(open(os.path.join(d, name)))

def png(name):
    p = os.path.join(out, name)
    assert open(p, "rb").read(8) == b"\x89PNG\r\n\x1a\n", p
    assert os.path.getsize(p) > 10000, p

def nonincreasing(xs):
    return all(b <= a for a, b in zip(xs, xs[1:]))

# table2
t = load("table2.json")
rows = t["rows"]
assert [(r["function"], r["algorithm"]) for r in rows] == [
    ("ackley", "abc"), ("ackley", "mabc"), ("schwefel", "abc"), ("schwefel", "mabc")], rows
for r in rows:
    assert r["cycles"] == [10, 30, 50]
    assert len(r["runs"]) == 100 and all(len(x) == 3 for x in r["runs"])
    assert len(r["mean_curve"]) == 51 and nonincreasing(r["mean_curve"])
    assert all(math.isfinite(v) for v in r["mean"] + r["std"])
    assert r["mean"][0] >= r["mean"][1] >= r["mean"][2]
ack = {r["algorithm"]: r for r in rows if r["function"] == "ackley"}
# The statistical check: fixed seeds 1-100, so the outcome is stable run to run.
assert ack["mabc"]["mean"][2] <= ack["abc"]["mean"][2], (ack["mabc"]["mean"], ack["abc"]["mean"])
png("table2.png")

def check_series(d, problems, algorithms, runs, cycles):
    got = [(s["problem"], s["algorithm"]) for s in d["series"]]
    want = [(p, a) for p in problems for a in algorithms]
    assert got == want, (got, want)
    for s in d["series"]:
        assert len(s["runs"]) == runs
        assert len(s["mean_J"]) == cycles + 1 and nonincreasing(s["mean_J"])
        assert len(s["mean_evaluations"]) == cycles + 1
        for r in s["runs"]:
            assert len(r["J"]) == cycles + 1 and nonincreasing(r["J"])
            assert all(math.isfinite(v) for v in r["J"])
            assert r["final"]["J"] == r["J"][-1]
            assert r["cycles"] == cycles and r["evaluations"] > 0
        sm = s["summary"]
        assert 0 <= sm["reached_runs"] <= sm["feasible_runs"] <= runs

def check_plan(entry, uavs):
    p = load(entry["file"])
    assert p["format"] == "apiary.plan/1"
    assert len(p["trajectories"]) == uavs and len(p["controls"]) == uavs
    n = len(p["trajectories"][0]["t_s"])
    assert n > 2 and all(len(u["x_m"]) == n for u in p["trajectories"])
    assert p["objective"]["J"] == entry["objective"]["J"]
    fine = entry["objective_fine"]   # the plan re-evaluated with 8x the RK4 sub-steps
    assert fine["substeps"] == 8 * 20 and math.isfinite(fine["formation_error_m"])
    return p

five = ["pso", "ga", "hpsoga", "abc", "mabc"]
for exp, scen, uavs in (("fig5", "paper_v5", 5), ("fig9", "line5", 5), ("fig10", "triangle7", 7)):
    d = load(exp + ".json")
    assert d["runs"] == 3 and d["cycles"] == 20 and d["quick"] is True
    check_series(d, [scen], five, 3, 20)
    assert [p["algorithm"] for p in d["plans"]] == ["mabc"]
    mabc = [s for s in d["series"] if s["algorithm"] == "mabc"][0]
    assert d["plans"][0]["objective"]["J"] == mabc["summary"]["final_min_J"]
    check_plan(d["plans"][0], uavs)
    assert len(d["scenarios"][scen]["targets"]) == uavs
    png(exp + "_convergence.png")
    if exp != "fig5":
        png(exp + "_trajectories_mabc.png")

d = load("fig6-8.json")
check_series(d, ["paper_v5", "paper_v5_dsafe5m"], ["mabc"], 3, 20)
assert d["scenarios"]["paper_v5"]["d_safe_m"] == 5000
assert d["scenarios"]["paper_v5_dsafe5m"]["d_safe_m"] == 5
assert sorted((p["scenario"], p["algorithm"]) for p in d["plans"]) == [
    ("paper_v5", "best"), ("paper_v5", "mabc"),
    ("paper_v5_dsafe5m", "best"), ("paper_v5_dsafe5m", "mabc")]
for p in d["plans"]:
    check_plan(p, 5)
for alg in ("mabc", "best"):
    for f in ("fig6", "fig7", "fig8"):
        png(f"{f}_{alg}.png")

d = load("ablations.json")
check_series(d, ["paper_v5", "ackley30", "schwefel30"],
             ["mabc", "mabc-sequential", "mabc-batch8", "mabc-batch32", "mabc-mr-wide", "abc",
              "abc-sequential"], 3, 20)
assert d["plans"] == []
png("ablations.png")

# --jobs 1 gives the same numbers as one job per core.
a, b = load("fig5.json"), load("fig5.json", one)
assert [r["J"] for s in a["series"] for r in s["runs"]] == \
       [r["J"] for s in b["series"] for r in s["runs"]]
print("reproduce all --quick: every experiment's outputs ok")
PY

# A failing plotting step fails the command and says which step and why.
if APIARY_PYTHON=/bin/false "$apiary" reproduce table2 --quick --out "$tmp/p" --progress never \
    > /dev/null 2> "$tmp/err.txt"; then
  echo "a failing plot step did not fail the command" >&2
  exit 1
fi
grep -q "plotting table2 failed (exit 1)" "$tmp/err.txt"

# --out that is a file: a clear error naming the flag.
touch "$tmp/file"
if "$apiary" reproduce fig5 --quick --out "$tmp/file" --no-plot --progress never \
    > /dev/null 2> "$tmp/err.txt"; then
  echo "--out pointing at a file was accepted" >&2
  exit 1
fi
grep -q -- "--out: '$tmp/file' exists and is not a directory" "$tmp/err.txt"
echo "reproduce: error paths ok"
