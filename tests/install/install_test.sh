#!/usr/bin/env bash
# `cmake --install` of a build tree, then a program outside the tree built against the
# installed package (find_package(Apiary), Apiary::core + Apiary::yaml) plans the V5.
# Usage: install_test.sh BUILD_DIR SRC_DIR
set -euo pipefail
build=$1; src=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log"
for f in lib/cmake/Apiary/ApiaryConfig.cmake include/apiary/optimizer.hpp include/apiary/config.hpp \
         share/apiary/config/scenarios/paper_v5.yaml; do
  [ -e "$tmp/prefix/$f" ] || { echo "FAIL: $f not installed"; cat "$tmp/install.log"; exit 1; }
done
cmake -S "$src/tests/install/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release > "$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; exit 1; }
cmake --build "$tmp/consumer" -j2 > "$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; exit 1; }
out=$("$tmp/consumer/plan_v5" "$tmp/prefix/share/apiary/config/scenarios/paper_v5.yaml" 20000)
echo "$out"
[[ "$out" == *"certificate passed"* ]] || { echo "FAIL: the consumer's plan did not pass"; exit 1; }
echo "install test: ok"
