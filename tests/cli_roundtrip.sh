#!/usr/bin/env bash
# End to end through the binary: plan writes a file, evaluate reads it back and prints the
# same objective; bad input gives one clear line and a non-zero exit.
set -euo pipefail
apiary=$1
src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

"$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --cycles 3 --seed 5 --threads 2 \
  --output "$tmp/plan.json" > "$tmp/plan.txt"
grep -q "feasible:" "$tmp/plan.txt" || fail "plan printed no summary"
"$apiary" evaluate --scenario "$src/config/scenarios/paper_v5.yaml" --candidate "$tmp/plan.json" > "$tmp/eval.json"
/usr/bin/python3 - "$tmp/plan.json" "$tmp/eval.json" <<'PY'
import json, sys
plan = json.load(open(sys.argv[1])); ev = json.load(open(sys.argv[2]))
# The plan's objective is its certificate's; evaluate certifies the same vector again.
assert plan["objective"] == ev["certificate"]["objective"], (plan["objective"], ev)
assert plan["certificate"] == ev["certificate"], (plan["certificate"], ev["certificate"])
print("evaluate reproduced the certified J =", ev["certificate"]["objective"]["J"])
PY

# Same seed, same plan, whatever the thread count.
"$apiary" plan --scenario "$src/config/scenarios/paper_v5.yaml" --cycles 3 --seed 5 --threads 1 \
  --output "$tmp/plan1.json" > /dev/null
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
for sub in plan evaluate functions bench; do "$apiary" $sub --help > /dev/null; done
echo "cli round trip: ok"
