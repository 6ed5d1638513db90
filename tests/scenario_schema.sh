#!/usr/bin/env bash
# docs/scenario.schema.json against the loader (`apiary validate`): the schema is a valid
# draft 2020-12 schema with the loader's keys, required keys and defaults; every shipped
# scenario and `apiary init`'s template (also with its optional keys uncommented) pass both;
# broken files (unknown or typo'd keys, missing keys, wrong types, wrong lengths, values
# out of range, bad enums) fail both, each naming the broken key.
set -euo pipefail
apiary=$1
src=$2
py=/usr/bin/python3
helper=$src/tests/scenario_schema.py
schema=$src/docs/scenario.schema.json
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# The schema itself, and its keys / required keys / defaults against scenario_yaml.cpp,
# the defaults table in the helper and docs/configuration.md.
"$py" "$helper" selfcheck "$schema" "$src" || fail "the schema does not match the loader"

# (a) Valid files: both verdicts say valid.
"$apiary" init "$tmp/init.yaml" > /dev/null
"$py" "$helper" uncomment "$tmp/init.yaml" "$tmp/init_full.yaml" || fail "uncomment"
# The uncommented template gives every key of the schema, each optional one at its default.
"$py" "$helper" coverage "$schema" "$tmp/init_full.yaml" || fail "the template's keys or defaults"
files=("$src"/config/scenarios/*.yaml "$src"/tests/formations/*.yaml "$tmp/init.yaml" \
       "$tmp/init_full.yaml")
[ "${#files[@]}" -ge 12 ] || fail "only ${#files[@]} scenario files found"
for f in "${files[@]}"; do
  rc=0
  "$apiary" validate "$f" > "$tmp/out.txt" 2>&1 || rc=$?
  [ "$rc" -eq 0 ] || { cat "$tmp/out.txt"; fail "apiary validate $f exited $rc (want 0)"; }
done
"$py" "$helper" check "$schema" "${files[@]}" > "$tmp/schema.txt" ||
  { cat "$tmp/schema.txt"; fail "a shipped scenario is invalid under the schema"; }
echo "valid under both: ${#files[@]} files"

# (b) Broken files: both verdicts say invalid, and both name the broken key (the file's
# name, which holds the mutant's, is cut from the output first).
"$py" "$helper" mutants "$tmp/init_full.yaml" "$tmp/mut" || fail "could not write the mutants"
n=0
for f in "$tmp"/mut/*.yaml; do
  name=$(basename "$f" .yaml)
  token=$(cat "$tmp/mut/$name.token")
  rc=0
  "$apiary" validate "$f" 2>&1 | sed "s|$f||g" > "$tmp/out.txt" || rc=$?
  [ "$rc" -eq 1 ] || { cat "$tmp/out.txt"; fail "$name: apiary validate exited $rc (want 1)"; }
  grep -qF -- "$token" "$tmp/out.txt" ||
    { cat "$tmp/out.txt"; fail "$name: apiary validate does not name $token"; }
  rc=0
  "$py" "$helper" check "$schema" "$f" 2>&1 | sed "s|$f||g" > "$tmp/schema.txt" || rc=$?
  [ "$rc" -eq 1 ] || { cat "$tmp/schema.txt"; fail "$name: the schema check exited $rc (want 1)"; }
  grep -qF -- "$token" "$tmp/schema.txt" ||
    { cat "$tmp/schema.txt"; fail "$name: the schema's verdict does not name $token"; }
  n=$((n + 1))
done
[ "$n" -ge 12 ] || fail "only $n mutated files"
echo "invalid under both: $n mutated files"
echo "PASS"
