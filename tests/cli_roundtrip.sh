#!/usr/bin/env bash
# End to end through the binary: plan writes a file, evaluate reads it back and prints the
# same objective; bad input gives one clear line and a non-zero exit.
set -euo pipefail
apiary=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# A plan that fails its certificate (3 cycles cannot reach the V): exit 3, NOT CERTIFIED
# first, no "certified"/"feasible" wording, and the file says so.
rc=0
"$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --cycles 3 --seed 5 --threads 2 \
  --output "$tmp/plan.json" > "$tmp/plan.txt" 2> "$tmp/plan.err" || rc=$?
[ "$rc" -eq 3 ] || { cat "$tmp/plan.txt" "$tmp/plan.err"; fail "a failed plan exited $rc (want 3)"; }
head -1 "$tmp/plan.txt" | grep -q "^NOT CERTIFIED: " || fail "the output does not lead with NOT CERTIFIED"
grep -q "  hint: " "$tmp/plan.txt" || fail "no hint for the failed plan"
grep -qi "(certified)\|feasible" "$tmp/plan.txt" && { cat "$tmp/plan.txt"; fail "certified/feasible wording on a failed plan"; }
grep -q "^apiary: NOT CERTIFIED: " "$tmp/plan.err" || fail "no NOT CERTIFIED line on stderr"
rc=0
"$apiary" evaluate --scenario "$src/config/scenarios/paper_v5.yaml" --candidate "$tmp/plan.json" \
  --json > "$tmp/eval.json" || rc=$?
[ "$rc" -eq 3 ] || fail "evaluate of a failed plan exited $rc (want 3)"
/usr/bin/python3 - "$tmp/plan.json" "$tmp/eval.json" <<'PY'
import json, sys
plan = json.load(open(sys.argv[1])); ev = json.load(open(sys.argv[2]))
assert plan["status"] == "not_certified" and ev["certified"] is False
assert ev["verdict"].startswith("NOT CERTIFIED: ")
# The plan's objective is its certificate's; evaluate certifies the same vector again.
assert plan["objective"] == ev["certificate"]["objective"], (plan["objective"], ev)
assert plan["objective"] == ev["objective"]
assert plan["certificate"] == ev["certificate"], (plan["certificate"], ev["certificate"])
assert list(ev)[:4] == ["certified", "verdict", "warnings", "certificate"], list(ev)
# The run is recorded: the seed asked for, the starts, the chosen one, the version.
run = plan["run"]
assert run["seed"] == 5 and run["optimizer"] == "best" and run["chosen_start"] >= 1, run
assert len(run["starts"]) == run["searched_starts"] + run["constructed_starts"], run
assert run["version"], run
print("evaluate reproduced the certified J =", ev["certificate"]["objective"]["J"])
PY
# Text mode leads with the verdict; the search model's numbers are labelled.
"$apiary" evaluate --scenario "$src/config/scenarios/paper_v5.yaml" --candidate "$tmp/plan.json" \
  > "$tmp/eval.txt" || true
head -1 "$tmp/eval.txt" | grep -q "^NOT CERTIFIED: " || fail "evaluate does not lead with NOT CERTIFIED"
grep -q "^search model only (20 RK4 steps per segment, the optimiser's own; not a result):" \
  "$tmp/eval.txt" || fail "search-model numbers not labelled"
# Against another scenario: a warning.
"$apiary" evaluate --scenario "$src/config/scenarios/line5.yaml" --candidate "$tmp/plan.json" \
  > /dev/null 2> "$tmp/other.err" || true
grep -q "apiary: warning: the plan was made for scenario 'paper_v5', not 'line5'" "$tmp/other.err" \
  || { cat "$tmp/other.err"; fail "no warning for another scenario"; }
# A FIFO is refused, not waited on.
mkfifo "$tmp/fifo.json"
rc=0
timeout 20 "$apiary" evaluate --scenario "$src/config/scenarios/paper_v5.yaml" \
  --candidate "$tmp/fifo.json" > /dev/null 2> "$tmp/fifo.err" || rc=$?
[ "$rc" -eq 1 ] || fail "a FIFO candidate: exit $rc (want 1; 124 is a hang)"
grep -q "is not a regular file" "$tmp/fifo.err" || fail "no clear FIFO error"

# validate and init: a template that loads; every problem listed; exit 0/1.
"$apiary" init "$tmp/new.yaml" > /dev/null
"$apiary" validate "$tmp/new.yaml" "$src/config/scenarios/paper_v5.yaml" > "$tmp/val.txt" \
  || { cat "$tmp/val.txt"; fail "the template or paper_v5 is not valid"; }
"$apiary" init "$tmp/new.yaml" > /dev/null 2>&1 && fail "init replaced a file without --force"
sed -e 's/d_comm_m: 45000 /d_com_m: 45000 /' -e 's/speed_mps: 200, heading_deg: 90}/speed_mps: 0.5, heading_deg: 90}/' \
  "$tmp/new.yaml" > "$tmp/typo.yaml"
grep -q "d_com_m" "$tmp/typo.yaml" || fail "the typo edit did not apply"
rc=0
"$apiary" validate "$tmp/typo.yaml" > "$tmp/val.txt" 2>&1 || rc=$?
[ "$rc" -eq 1 ] || fail "validate of a bad file exited $rc (want 1)"
grep -q "constraints.d_com_m is not a known key of constraints: did you mean constraints.d_comm_m?" \
  "$tmp/val.txt" || { cat "$tmp/val.txt"; fail "no typo suggestion"; }
sed -e 's/speed_mps: 200, heading_deg: 90}/speed_mps: 0.5, heading_deg: 90}/' "$tmp/new.yaml" > "$tmp/slow.yaml"
"$apiary" validate "$tmp/slow.yaml" > "$tmp/val.txt" 2>&1 || true
[ "$(grep -c 'speed_mps = 0.5: must be >' "$tmp/val.txt")" -eq 5 ] || { cat "$tmp/val.txt"; fail "not every broken rule listed"; }

# Same seed, same plan, whatever the thread count.
"$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --cycles 3 --seed 5 --threads 1 \
  --output "$tmp/plan1.json" > /dev/null 2>&1 || [ $? -eq 3 ]
/usr/bin/python3 - "$tmp/plan.json" "$tmp/plan1.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert a["decision_vector"] == b["decision_vector"]
PY

# The refinement too: two starts refined on 2 threads (in parallel) and on 1 (in turn).
for t in 1 2; do
  "$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --evals 20000 --starts 2 --seed 4 \
    --threads $t --progress never --output "$tmp/refined$t.json" > "$tmp/refined$t.txt"
done
grep -q "refinement: improved" "$tmp/refined1.txt" || { cat "$tmp/refined1.txt"; fail "no refinement"; }
grep -q "PASSED" "$tmp/refined1.txt" || { cat "$tmp/refined1.txt"; fail "certificate did not pass"; }
/usr/bin/python3 - "$tmp/refined1.json" "$tmp/refined2.json" <<'PY'
import json, sys
a = json.load(open(sys.argv[1])); b = json.load(open(sys.argv[2]))
assert a["decision_vector"] == b["decision_vector"], "refined plans differ between 1 and 2 threads"
assert a["certificate"] == b["certificate"]
print("refined plan identical for 1 and 2 threads: T =", a["objective"]["T"])
PY

expect_error() {  # expect_error "message part" cmd...
  local want=$1; shift
  if "$@" > "$tmp/out" 2> "$tmp/err"; then fail "expected failure: $*"; fi
  grep -qF -- "$want" "$tmp/err" || { cat "$tmp/err"; fail "missing '$want'"; }
}
expect_error "--optimizer = 'sa': must be one of" \
  "$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --optimizer sa
expect_error "--cycles" "$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --cycles -3
# A bad command line: one line, exit 2.
rc=0
"$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --cycles -3 > /dev/null 2> "$tmp/err" || rc=$?
[ "$rc" -eq 2 ] || fail "a bad flag exited $rc (want 2)"
[ "$(wc -l < "$tmp/err")" -eq 1 ] || { cat "$tmp/err"; fail "the parser error is not one line"; }
grep -q "^apiary: error: .*(see apiary --help)$" "$tmp/err" || { cat "$tmp/err"; fail "not the one-line form"; }
sed 's/segments: 5 /segments: 0 /' "$src/config/scenarios/paper_v5.yaml" > "$tmp/bad.yaml"
expect_error "bad.yaml:58: cptd.segments = 0: must lie in [1, 10000]" \
  "$apiary" plan --scenario "$tmp/bad.yaml"
# --output is checked before the run and never replaces what it must not.
v5="$src/config/scenarios/paper_v5.yaml"
expect_error "--output = '/dev/null': is not a regular file" \
  "$apiary" plan --scenario "$v5" --cycles 1 --output /dev/null
expect_error "is a directory: must name a file" "$apiary" plan --scenario "$v5" --cycles 1 --output "$tmp"
ln -s "$tmp/plan.json" "$tmp/link.json"
expect_error "is a symbolic link" "$apiary" plan --scenario "$v5" --cycles 1 --output "$tmp/link.json"
cp "$v5" "$tmp/v5copy.yaml"
expect_error "is the input file" "$apiary" plan --scenario "$tmp/v5copy.yaml" --cycles 1 --output "$tmp/v5copy.yaml"
cmp -s "$v5" "$tmp/v5copy.yaml" || fail "the scenario file was changed"
expect_error "does not exist" "$apiary" plan --scenario "$v5" --cycles 1 --output "$tmp/no/such/dir/p.json"
ls "$tmp" | grep -q 'XXXXXX\|\.tmp' && fail "a temporary file was left behind"
# Threads that cannot be created: a clear error, no hang, no crash.
if ( ulimit -v 2000000; timeout 60 "$apiary" plan --scenario "$v5" --cycles 1 --threads 1024 \
       > "$tmp/out" 2> "$tmp/err" ); then
  echo "note: 1024 threads could be created under ulimit -v 2000000 here; check skipped"
else
  rc=$?
  [ "$rc" -eq 1 ] || { cat "$tmp/err"; fail "--threads 1024 under ulimit -v: exit $rc (want 1)"; }
  grep -q "could start only" "$tmp/err" || { cat "$tmp/err"; fail "no clear thread error"; }
fi
/usr/bin/python3 -c "import json; json.dump({'decision_vector': [1.0]*10}, open('$tmp/short.json','w'))"
expect_error "decision_vector has 10 values" \
  "$apiary" evaluate --scenario "$src/config/scenarios/paper_v5.yaml" --candidate "$tmp/short.json"
# A plan file with a duplicate key, or a number that overflows: named, not echoed.
printf '{"decision_vector":[1],"decision_vector":[2]}' > "$tmp/dup.json"
expect_error "dup.json: key 'decision_vector' appears twice" \
  "$apiary" evaluate --scenario "$v5" --candidate "$tmp/dup.json"
/usr/bin/python3 -c "open('$tmp/ovf.json','w').write('{\"decision_vector\":[1' + '0'*1000000 + 'e99999]}')"
expect_error "ovf.json: not valid JSON: number overflow" \
  "$apiary" evaluate --scenario "$v5" --candidate "$tmp/ovf.json"
[ "$(wc -c < "$tmp/err")" -lt 400 ] || fail "the overflow error echoes the input ($(wc -c < "$tmp/err") bytes)"
# YAML nested too deep: a reason, not "bad file".
/usr/bin/python3 -c "open('$tmp/deep.yaml','w').write('a: ' + '['*5000 + ']'*5000 + chr(10))"
expect_error "deep.yaml:1: not valid YAML: nested 500 levels deep" "$apiary" plan --scenario "$tmp/deep.yaml"
# Found by fuzzing: a cycle budget that overflowed the hybrid's share; a 3000-digit value
# echoed whole in the error.
sed 's/^  evaluations: 100000 .*/  cycles: 9223372036854775807/' "$src/config/optimizers/apiary.yaml" > "$tmp/cyc.yaml"
expect_error "budget.cycles = 9223372036854775807: must lie in [0, 100000000]" \
  "$apiary" plan --scenario "$v5" --preset "$tmp/cyc.yaml"
/usr/bin/python3 - "$v5" "$tmp/long.yaml" << 'PY'
import re, sys
text = open(sys.argv[1]).read()
open(sys.argv[2], "w").write(re.sub(r"gravity_mps2: [0-9.]+", "gravity_mps2: " + "9" * 3000, text))
PY
expect_error "airframe.gravity_mps2 = '9999999999999999999999999999999999999999... (3000 characters)'" \
  "$apiary" plan --scenario "$tmp/long.yaml"
[ "$(wc -c < "$tmp/err")" -lt 400 ] || fail "the error echoes the 3000-digit value"
"$apiary" functions --function ackley --optimizer abc --dim 5 --cycles 20 > "$tmp/f.txt"
grep -q "abc on ackley" "$tmp/f.txt" || fail "functions printed no summary"
for sub in plan evaluate validate init export plot functions bench; do "$apiary" $sub --help > /dev/null; done
echo "cli round trip: ok"
