#!/usr/bin/env bash
# `apiary export` and `apiary plot` on a small plan: the CSV tables' headers and row counts
# match the plan file, the PNG figures exist and are PNGs whose titles say "certified" only
# for a plan whose certificate passed; bad input gives one `apiary: error:` line, a non-zero
# exit and no output.
# Usage: plan_export.sh APIARY SOURCE_DIR
set -euo pipefail
apiary=$1
src=$2
py=/usr/bin/python3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# A quick plan (it usually fails its certificate: a plan file is written either way; exit 3
# is the failed certificate's code where `apiary plan` has one).
rc=0
"$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --seed 1 --evals 4000 --starts 1 \
  --threads 1 --progress never --output "$tmp/plan.json" > "$tmp/plan.txt" || rc=$?
[ "$rc" -eq 0 ] || [ "$rc" -eq 3 ] || { cat "$tmp/plan.txt"; fail "apiary plan exited $rc"; }
[ -s "$tmp/plan.json" ] || fail "apiary plan wrote no plan file"
echo "apiary plan exited $rc"

# ---- export ----
"$apiary" export "$tmp/plan.json" --csv "$tmp/csv/new" > "$tmp/export.txt"
cat "$tmp/export.txt"
for f in summary trajectories controls pairs pair_extremes terminal; do
  grep -q "^wrote $tmp/csv/new/$f.csv (" "$tmp/export.txt" || fail "export did not report $f.csv"
done
"$apiary" export "$tmp/plan.json" --csv "$tmp/csv/ext" --pairs extremes > /dev/null
[ ! -e "$tmp/csv/ext/pairs.csv" ] && [ -s "$tmp/csv/ext/pair_extremes.csv" ] ||
  fail "--pairs extremes"

"$py" - "$tmp/plan.json" "$tmp/csv/new" <<'PY'
import csv, json, os, sys
plan = json.load(open(sys.argv[1])); d = sys.argv[2]
def table(name, header):
    rows = list(csv.reader(open(os.path.join(d, name), newline="")))
    assert rows[0] == header.split(","), (name, rows[0])
    return rows[1:]
assert not [f for f in os.listdir(d) if not f.endswith(".csv")], os.listdir(d)  # no temporaries
ids = plan["uavs"]; n = len(ids); tr = plan["trajectories"]; K = len(tr[0]["t_s"])
rows = table("trajectories.csv", "uav,t_s,x_m,y_m,z_m,v_mps,gamma_rad,chi_rad")
assert len(rows) == n * K, (len(rows), n, K)
keys = ["t_s", "x_m", "y_m", "z_m", "v_mps", "gamma_rad", "chi_rad"]
for r, (i, k) in zip(rows, [(i, k) for i in range(n) for k in range(K)]):
    assert int(r[0]) == ids[i], r
    assert [float(x) for x in r[1:]] == [tr[i][c][k] for c in keys], (r, i, k)  # exact
rows = table("controls.csv", "uav,segment,start_s,duration_s,thrust_n,load_factor,roll_rad")
segs = [(c["uav"], p + 1, s) for c in plan["controls"] for p, s in enumerate(c["segments"])]
assert len(rows) == len(segs), (len(rows), len(segs))
for r, (u, p, s) in zip(rows, segs):
    assert (int(r[0]), int(r[1])) == (u, p), r
    assert [float(x) for x in r[2:]] == [s[c] for c in
            ("start_s", "duration_s", "thrust_n", "load_factor", "roll_rad")], r
rows = table("pairs.csv", "t_s,uav_a,uav_b,distance_m")
assert len(rows) == K * n * (n - 1) // 2, len(rows)
grid_min = min(float(r[3]) for r in rows)
# The file's own bound is over its (finer or equal) rollout grid: never above the samples'.
assert plan["min_pair_distance_m"] <= grid_min * (1 + 1e-12), (grid_min, plan["min_pair_distance_m"])
ext = table("pair_extremes.csv",
            "t_s,min_distance_m,min_uav_a,min_uav_b,max_distance_m,max_uav_a,max_uav_b")
assert len(ext) == K, len(ext)
assert min(float(r[1]) for r in ext) == grid_min
summary = {r[0]: r[1] for r in table("summary.csv", "key,value,unit")}
cert = plan["certificate"]
assert float(summary["T"]) == plan["objective"]["T"], summary["T"]
for k in ("J", "J1", "J2", "J3"):
    assert float(summary[k]) == plan["objective"][k], k
assert summary["certificate"] == ("passed" if cert["passed"] else "failed"), summary
assert summary["certificate_failure"] == cert["failure"]
assert float(summary["max_terminal_error_m"]) == cert["max_terminal_error_m"]
assert summary["verdict"] == ("certified" if cert["passed"] else "NOT CERTIFIED: " + cert["failure"])
assert int(summary["trajectory_samples"]) == K and int(summary["uavs"]) == n
term = table("terminal.csv", "uav,terminal_error_m,terminal_velocity_error_mps")
assert [int(r[0]) for r in term] == ids
assert [float(r[1]) for r in term] == [e["terminal_error_m"] for e in cert["terminal_errors"]]
print(f"export: {n} UAVs x {K} samples, {len(segs)} segments, certificate {summary['certificate']}")

# Copies for the checks below: no certificate, and a certificate marked passed.
del plan["certificate"]
json.dump(plan, open(os.path.join(os.path.dirname(sys.argv[1]), "uncertified.json"), "w"))
plan = json.load(open(sys.argv[1]))
plan["certificate"]["passed"] = True; plan["certificate"]["failure"] = ""
json.dump(plan, open(os.path.join(os.path.dirname(sys.argv[1]), "passed.json"), "w"))
# As written before plan files recorded d_safe, d_comm and the targets: plot falls back on
# the plan's scenario_file (an absolute path here).
plan = json.load(open(sys.argv[1]))
for k in ("d_safe_m", "d_comm_m", "target_offsets_m"):
    plan.pop(k, None)
json.dump(plan, open(os.path.join(os.path.dirname(sys.argv[1]), "older.json"), "w"))
# Bad plan files: wrong sizes, a null where a number belongs, a missing key.
plan = json.load(open(sys.argv[1])); plan["trajectories"][1]["x_m"].pop()
json.dump(plan, open(os.path.join(os.path.dirname(sys.argv[1]), "short.json"), "w"))
plan = json.load(open(sys.argv[1])); plan["trajectories"][2]["z_m"][7] = None
json.dump(plan, open(os.path.join(os.path.dirname(sys.argv[1]), "null.json"), "w"))
plan = json.load(open(sys.argv[1])); del plan["objective"]["T"]
json.dump(plan, open(os.path.join(os.path.dirname(sys.argv[1]), "no_T.json"), "w"))
PY
"$apiary" export "$tmp/uncertified.json" --csv "$tmp/csv/unc" > /dev/null
grep -qx "certificate,absent," "$tmp/csv/unc/summary.csv" || fail "uncertified summary"
[ ! -e "$tmp/csv/unc/terminal.csv" ] || fail "terminal.csv without a certificate"

# ---- plot ----
# PNG magic bytes, and the title each figure stores in its PNG text.
check_pngs() {  # check_pngs DIR EXPECTED_TITLE_PART FORBIDDEN_TITLE_PART
  "$py" - "$@" <<'PY'
import os, struct, sys, zlib
d, want, forbid = sys.argv[1:4]
def texts(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    out, at = {}, 8
    while at < len(data):
        n, kind = struct.unpack(">I4s", data[at:at + 8]); body = data[at + 8:at + 8 + n]
        if kind == b"tEXt":
            k, v = body.split(b"\0", 1); out[k.decode("latin-1")] = v.decode("latin-1")
        elif kind == b"iTXt":
            k, rest = body.split(b"\0", 1)
            flag, rest = rest[0], rest[2:]
            rest = rest.split(b"\0", 2)[2]
            out[k.decode()] = (zlib.decompress(rest) if flag else rest).decode()
        at += 12 + n
    return out
names = ["top_view.png", "altitude.png", "pair_distances.png", "controls.png"]
assert sorted(os.listdir(d)) == sorted(names), os.listdir(d)  # and no temporaries
for name in names:
    t = texts(os.path.join(d, name))
    assert os.path.getsize(os.path.join(d, name)) > 10000, name
    assert want in t["Title"], (name, t["Title"])
    assert not forbid or forbid not in t["Title"], (name, t["Title"])
    if name == "pair_distances.png":
        assert "d_safe = 5000 m" in t["Description"] and "d_comm = 45000 m" in t["Description"], t
print(f"{d}: 4 PNGs, titled '{t['Title']}'")
PY
}
"$apiary" plot "$tmp/plan.json" --out "$tmp/fig/plan" > "$tmp/plot.txt"
cat "$tmp/plot.txt"
[ "$(grep -c '^wrote ' "$tmp/plot.txt")" -eq 4 ] || fail "plot did not report 4 figures"
verdict=$("$py" -c 'import json,sys; c=json.load(open(sys.argv[1]))["certificate"]
print("certified" if c["passed"] else "NOT CERTIFIED: " + c["failure"])' "$tmp/plan.json")
case "$verdict" in
  certified) want=", certified" forbid="NOT CERTIFIED" ;;
  *) want=$verdict forbid="" ;;
esac
check_pngs "$tmp/fig/plan" "$want" "$forbid"
"$apiary" plot "$tmp/uncertified.json" --out "$tmp/fig/unc" \
  --scenario "$src/config/scenarios/paper_v5.yaml" > /dev/null
check_pngs "$tmp/fig/unc" "NOT CERTIFIED: the plan file has no certificate" ""
"$apiary" plot "$tmp/older.json" --out "$tmp/fig/older" > "$tmp/older.txt" 2> "$tmp/older.err"
grep -q "from the plan's scenario_file $src/config/scenarios/paper_v5.yaml" "$tmp/older.txt" ||
  { cat "$tmp/older.txt" "$tmp/older.err"; fail "no scenario_file fallback"; }
[ ! -s "$tmp/older.err" ] || { cat "$tmp/older.err"; fail "warnings on the fallback"; }
check_pngs "$tmp/fig/older" "$want" "$forbid"
"$apiary" plot "$tmp/passed.json" --out "$tmp/fig/passed" \
  --scenario "$src/config/scenarios/paper_v5.yaml" > /dev/null
check_pngs "$tmp/fig/passed" ", certified" "NOT CERTIFIED"

# ---- errors: one line, the file, the field, the rule; nothing written ----
expect_error() {  # expect_error "message part" cmd...
  local want=$1; shift
  local rc=0
  "$@" > "$tmp/out" 2> "$tmp/err" || rc=$?
  [ "$rc" -ne 0 ] && [ "$rc" -lt 128 ] || fail "expected a clean failure (exit $rc): $*"
  [ "$(wc -l < "$tmp/err")" -eq 1 ] || { cat "$tmp/err"; fail "more than one line: $*"; }
  grep -q "^apiary: error: " "$tmp/err" || { cat "$tmp/err"; fail "not the one-line form: $*"; }
  grep -qF -- "$want" "$tmp/err" || { cat "$tmp/err"; fail "missing '$want'"; }
}
echo '{"decision_vector": [1, 2]}' > "$tmp/other.json"
expect_error "other.json: format is missing: not an apiary plan file" \
  "$apiary" export "$tmp/other.json" --csv "$tmp/bad"
expect_error "other.json: format is missing: not an apiary plan file" \
  "$apiary" plot "$tmp/other.json" --out "$tmp/bad"
expect_error "nothere.json: cannot open the file" "$apiary" export "$tmp/nothere.json" --csv "$tmp/bad"
expect_error "nothere.json: cannot open the file" "$apiary" plot "$tmp/nothere.json" --out "$tmp/bad"
expect_error "short.json: trajectories[1].x_m has" "$apiary" export "$tmp/short.json" --csv "$tmp/bad"
expect_error "null.json: trajectories[2].z_m[7] = null: must be a finite number" \
  "$apiary" export "$tmp/null.json" --csv "$tmp/bad"
expect_error "no_T.json: objective.T is missing" "$apiary" plot "$tmp/no_T.json" --out "$tmp/bad"
[ ! -e "$tmp/bad" ] || fail "a refused plan file left output behind"
touch "$tmp/a_file"
expect_error "--csv = '$tmp/a_file': is a file" "$apiary" export "$tmp/plan.json" --csv "$tmp/a_file"
expect_error "--out = '$tmp/a_file': is a file" "$apiary" plot "$tmp/plan.json" --out "$tmp/a_file"
mkdir -p "$tmp/csv/dir/pairs.csv"
expect_error "pairs.csv' is a directory: refused" \
  "$apiary" export "$tmp/plan.json" --csv "$tmp/csv/dir"
expect_error "not this plan's scenario" \
  "$apiary" plot "$tmp/plan.json" --out "$tmp/bad" --scenario "$src/config/scenarios/triangle7.yaml"
APIARY_PYTHON="$tmp/no-python" expect_error "python3-matplotlib" \
  "$apiary" plot "$tmp/plan.json" --out "$tmp/bad"
[ ! -e "$tmp/bad" ] || fail "a refused plot left output behind"
echo "plan_export: passed"
