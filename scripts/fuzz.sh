#!/usr/bin/env bash
# Builds the libFuzzer targets (tests/fuzz/) into build-fuzz with clang and runs each for a
# bounded time or number of runs, one after another, from a copy of its seed corpus.
#
# Usage: scripts/fuzz.sh [--seconds S | --runs N] [--jobs 1] [target...]
#   --seconds S   run each target for S seconds (default 10)
#   --runs N      run each target for N inputs instead (with --seconds too: whichever first)
#   --jobs J      build jobs (default 2); the fuzzers always run one at a time
#   target...     fuzz_scenario, fuzz_eval_batch, ... (default: all; see the list printed)
# Env: APIARY_FUZZ_BUILD_DIR (default: build-fuzz), APIARY_FUZZ_OUT (default: a fresh temporary
#      directory: working corpora, logs, crash files), APIARY_FUZZ_SEED (default 1),
#      APIARY_FUZZ_ARGS (extra libFuzzer flags), APIARY_FUZZ_STRICT=1 (error-message checks)
#
# Prints one line per target (executions, crashes, seconds) and exits 1 if any target found
# a crash, a timeout (> 2 s per input) or ran out of memory (> 2 GB), printing the path of the
# kept input. The committed corpus (tests/fuzz/corpus/) is never modified. No network use.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"

seconds=""
runs=""
jobs=2
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "fuzz: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ -z "$seconds$runs" ] && seconds=10
case "$seconds$runs" in *[!0-9]*) echo "fuzz: --seconds and --runs take whole numbers" >&2; exit 2 ;; esac

build=${APIARY_FUZZ_BUILD_DIR:-build-fuzz}
seed=${APIARY_FUZZ_SEED:-1}
command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (Debian: apt-get install clang libclang-rt-14-dev)" >&2; exit 2; }

# tests/CMakeLists.txt adds tests/fuzz with -DAPIARY_FUZZ=ON. (-U: a build directory
# configured by an earlier version of this script with a project-include hook drops it.)
hook=(-UCMAKE_PROJECT_INCLUDE)
t0=$(date +%s)
echo "fuzz: configuring and building $build (clang, RelWithDebInfo, ASan+UBSan+libFuzzer)"
mkdir -p "$build"
cmake -S . -B "$build" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DAPIARY_FUZZ=ON "${hook[@]}" >"$build/fuzz-configure.log" 2>&1 ||
  { cat "$build/fuzz-configure.log" >&2; exit 2; }
cmake --build "$build" --target fuzz_all -j "$jobs" >"$build/fuzz-build.log" 2>&1 ||
  { grep -E 'error|Error' "$build/fuzz-build.log" | head -20 >&2
    echo "fuzz: build failed (log: $build/fuzz-build.log)" >&2; exit 2; }
echo "fuzz: built in $(($(date +%s) - t0)) s"

mapfile -t all < "$build/fuzz-targets.txt"
[ ${#targets[@]} -eq 0 ] && targets=("${all[@]}")
for t in "${targets[@]}"; do
  printf '%s\n' "${all[@]}" | grep -qx "$t" || { echo "fuzz: no target $t (have: ${all[*]})" >&2; exit 2; }
done

out=${APIARY_FUZZ_OUT:-$(mktemp -d "${TMPDIR:-/tmp}/apiary-fuzz.XXXXXX")}
mkdir -p "$out"
declare -A dict=([fuzz_scenario]=scenario [fuzz_preset]=preset [fuzz_plan_file]=plan)
# Leak checking stays on (a leak per input is a finding); symbolised stacks.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=0
printf '%-24s %12s %8s %8s  %s\n' target executions crashes seconds note
for t in "${targets[@]}"; do
  work="$out/$t"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp -R "$build/fuzz-corpus/$t/." "$work/corpus/" 2>/dev/null || true
  args=(-seed="$seed" -timeout=2 -rss_limit_mb=2048 -print_final_stats=1
        -artifact_prefix="$work/artifacts/" -close_fd_mask=1)
  [ -n "$runs" ] && args+=(-runs="$runs")
  [ -n "$seconds" ] && args+=(-max_total_time="$seconds")
  d=${dict[$t]:-cdr}
  args+=(-dict="$here/tests/fuzz/dict/$d.dict")
  # shellcheck disable=SC2206
  args+=(${APIARY_FUZZ_ARGS:-})
  s0=$(date +%s.%N)
  rc=0
  "$build/bin/$t" "${args[@]}" "$work/corpus" >"$work/log" 2>&1 || rc=$?
  s1=$(date +%s.%N)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  crashes=$(find "$work/artifacts" -type f | wc -l)
  note=""
  if [ "$rc" -ne 0 ] || [ "$crashes" -gt 0 ]; then
    failed=1
    kept=$(find "$work/artifacts" -type f | head -1)
    note="FOUND (exit $rc): ${kept:-see $work/log}; log $work/log"
    [ "$crashes" -eq 0 ] && crashes=1
  fi
  printf '%-24s %12s %8s %8.1f  %s\n' "$t" "${execs:-?}" "$crashes" "$(awk -v a="$s0" -v b="$s1" 'BEGIN { print b - a }')" "$note"
done
echo "fuzz: total $(($(date +%s) - t0)) s; working corpora and logs in $out"
if [ "$failed" -ne 0 ]; then
  echo "fuzz: FAILED: a target found a crash; reproduce with: $build/bin/<target> <file>" >&2
  exit 1
fi
