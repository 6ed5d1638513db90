#!/usr/bin/env bash
# Installs Apiary's Debian 12 packages (if missing) and builds it into ./build.
# Usage: scripts/setup.sh            (run as root, or with sudo available)
# Env:   APIARY_BUILD_DIR (default: build), APIARY_JOBS (default: nproc)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
cd "$here"

mapfile -t pkgs < <(grep -v -E '^\s*(#|$)' scripts/debian-packages.txt)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

build=${APIARY_BUILD_DIR:-build}
jobs=${APIARY_JOBS:-$(nproc)}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs"
echo "setup: built $build/bin/apiary"
