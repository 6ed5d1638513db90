#!/usr/bin/env bash
# The command line explains itself (issue 22, item 7): the --help of every binary, of every
# `apiary` subcommand and of every `apiary-station` subcommand, and the error of a bad option.
#   help_texts.sh SOURCE_DIR BUILD_DIR BINARY...
# An empty BINARY is skipped (apiary-cyclone-station without Cyclone DDS). Fails, naming the
# binary and the option, on
#   - an option, positional or subcommand without a description;
#   - any help text naming the absolute source or build tree (the "Usage:" line, which only
#     echoes argv[0], excepted): show "config/... (shipped)" instead;
#   - a flag that shows a default like --no-plot{false};
#   - a default printed in %g exponent form (=1.76723e+09);
#   - a bad option that does not give exit code 2 and exactly one stderr line
#     "NAME: error: ... (see NAME --help)" (apiary/process/parse_command_line.hpp).
set -uo pipefail
src=$1
build=$2
shift 2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# One help text: name (for messages) and argv. Writes $tmp/help/<n>.{txt,name}.
mkdir -p "$tmp/help"
n=0
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
help_of() {
  local name=$1
  shift
  n=$((n + 1))
  local rc=0
  "$@" --help > "$tmp/help/$n.txt" 2> "$tmp/help/$n.err" || rc=$?
  echo "$name" > "$tmp/help/$n.name"
  [ "$rc" -eq 0 ] || fail "$name --help exited $rc (want 0): $(head -3 "$tmp/help/$n.err")"
  [ -s "$tmp/help/$n.txt" ] || fail "$name --help printed nothing on stdout"
  [ -s "$tmp/help/$n.err" ] && fail "$name --help wrote to stderr: $(head -3 "$tmp/help/$n.err")"
}
# A bad option: exit 2 and one line "NAME: error: ... (see NAME --help)" on stderr.
bad_option() {
  local name=$1 label=$2
  shift 2
  local rc=0
  "$@" --no-such-option-xyz > "$tmp/bad.out" 2> "$tmp/bad.err" < /dev/null || rc=$?
  [ "$rc" -eq 2 ] || fail "$label --no-such-option-xyz exited $rc (want 2)"
  local lines
  lines=$(wc -l < "$tmp/bad.err")
  [ "$lines" -eq 1 ] || fail "$label --no-such-option-xyz: $lines stderr lines (want 1): $(head -5 "$tmp/bad.err")"
  grep -Eq "^$name: error: .+ \(see $name --help\)\$" "$tmp/bad.err" ||
    fail "$label --no-such-option-xyz: stderr is not '$name: error: ... (see $name --help)': $(head -3 "$tmp/bad.err")"
  [ -s "$tmp/bad.out" ] && fail "$label --no-such-option-xyz printed on stdout: $(head -3 "$tmp/bad.out")"
}

binaries=0
for bin in "$@"; do
  [ -n "$bin" ] || continue
  [ -x "$bin" ] || { fail "$bin: not an executable"; continue; }
  binaries=$((binaries + 1))
  name=$(basename "$bin")
  help_of "$name" "$bin"
  bad_option "$name" "$name" "$bin"
  case $name in
    apiary | apiary-station)
      # Every subcommand its --help lists.
      subs=$(awk '/^Subcommands:/ {on = 1; next} on && /^  [^ ]/ {print $1} on && /^$/ {on = 0}' \
        "$tmp/help/$n.txt")
      [ -n "$subs" ] || fail "$name --help lists no subcommands"
      for sub in $subs; do
        help_of "$name $sub" "$bin" "$sub"
        bad_option "$name" "$name $sub" "$bin" "$sub"
      done
      ;;
  esac
done
[ "$binaries" -ge 1 ] || fail "no binaries given"

# `apiary functions` takes only the run options that apply to a benchmark function.
for f in "$tmp"/help/*.name; do
  [ "$(cat "$f")" = "apiary functions" ] || continue
  for opt in --starts --construct --kernel; do
    grep -q "^  $opt " "${f%.name}.txt" && fail "apiary functions --help lists $opt (it does not apply)"
  done
done

/usr/bin/python3 - "$tmp/help" "$src" "$build" > "$tmp/check.txt" <<'PY'
import os, re, sys
helps, src, build = sys.argv[1:4]
problems = []
WIDTH = 30  # CLI11's column: the description starts here, or on the next line so indented

def report(key, what):
    problems.append("%s: %s" % (key, what))

def inline(head):
    # The description starts at the column when the name and its options end before it: two
    # spaces of padding, or one after a complete name (a name longer than the column may
    # have a space there: --rate-hz FLOAT:FLOAT in [1 - 1000]).
    if head.endswith("  "):
        return True
    h = head[:-1]
    return (head.endswith(" ") and h.count("[") == h.count("]") and h.count("{") == h.count("}")
            and not re.search(r"( in| -|:)$", h))

entries = 0
for f in sorted(os.listdir(helps), key=lambda f: (len(f), f)):
    if not f.endswith(".txt"):
        continue
    name = open(os.path.join(helps, f[:-4] + ".name")).read().strip()
    lines = open(os.path.join(helps, f)).read().split("\n")
    in_entries = False  # after a section title (Options:, Positionals:, Subcommands:, a group)
    key = name          # the entry the line belongs to
    for i, line in enumerate(lines):
        if re.match(r"^\S.*:$", line) and not line.startswith("Usage:"):
            in_entries, key = True, name
        entry = in_entries and re.match(r"^  \S", line)
        if entry:
            key = "%s %s" % (name, line.split()[0])
        # The trees, anywhere but in the usage line (it echoes argv[0]).
        if not line.startswith("Usage:"):
            for tree, label in ((build, "build path"), (src, "source path")):
                if tree in line:
                    report(key, label)
                    break
        if not entry:
            continue  # the title, the usage, a section title, a description on its own line
        entries += 1
        nxt = lines[i + 1] if i + 1 < len(lines) else ""
        if re.match(r"^ {%d}\S" % WIDTH, nxt):
            head, desc = line, nxt.strip()
        elif len(line) > WIDTH and line[WIDTH] != " " and inline(line[:WIDTH]):
            head, desc = line[:WIDTH], line[WIDTH:].strip()
        else:
            head, desc = line, ""
        head = head.strip()
        if not desc:
            report(key, "no description (%r)" % head)
        if re.search(r"\{(true|false)\}", head):
            report(key, "a flag that shows a default (%r)" % head)
        m = re.search(r"=(\S*?\d(?:\.\d*)?[eE][+-]?\d+\S*)", head)
        if m:
            report(key, "a default in exponent form (=%s)" % m.group(1))

print("checked %d entries of %d help texts" % (entries, len([f for f in os.listdir(helps) if f.endswith(".txt")])))
for p in dict.fromkeys(problems):
    print("FAIL: " + p)
sys.exit(1 if problems else 0)
PY
rc=$?
cat "$tmp/check.txt"
[ "$rc" -eq 0 ] || failures=$((failures + 1))
if [ "$failures" -ne 0 ]; then
  echo "help_texts: FAILED"
  exit 1
fi
echo "help_texts: ok ($binaries binaries)"
