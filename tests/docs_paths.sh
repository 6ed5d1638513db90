#!/usr/bin/env bash
# Every repository path written in backticks in README.md and docs/*.md must exist, so that
# the docs' file lists ("how to add an optimiser", ...) cannot silently go stale.
# Usage: docs_paths.sh SOURCE_DIR
set -euo pipefail
cd "$1"
missing=0
checked=0
while IFS=: read -r file path; do
  case "$path" in
    *'<'* | *'*'* | rt/* | out/* | build/* | /*) continue ;;
  esac
  checked=$((checked + 1))
  if [ ! -e "$path" ]; then
    echo "docs_paths: $file names \`$path\`, which does not exist"
    missing=$((missing + 1))
  fi
done < <(grep -oH '`[A-Za-z0-9_.-]*/[A-Za-z0-9_./<>*-]*\.[a-z]\{1,5\}`' README.md docs/*.md | tr -d '`' | sort -u)
echo "docs_paths: $checked paths checked, $missing missing"
[ "$missing" -eq 0 ]
