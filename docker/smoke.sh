#!/usr/bin/env bash
# Builds the Docker image for real without a Docker engine, and runs the demo inside it
# (docs/docker.md): a debootstrap'd Debian 12 base imported into podman, `podman build`
# with chroot isolation, then the image's own apiary-demo run by chroot.
# Run as root from the repository root. APIARY_BASE_CACHE (default
# /var/cache/apiary/bookworm-minbase.tgz) keeps the base between runs.
set -euo pipefail
cd "$(dirname "$0")/.."
need=()
command -v podman > /dev/null || need+=(podman)
command -v debootstrap > /dev/null || need+=(debootstrap)
if [ ${#need[@]} -gt 0 ]; then
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" > /dev/null
fi
base=${APIARY_BASE_CACHE:-/var/cache/apiary/bookworm-minbase.tgz}
if [ ! -s "$base" ]; then
  # The mirror comes from this machine's own apt sources (deb822 or one-line format); there
  # is no built-in fallback.
  mirror=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/*.sources 2>/dev/null || true)
  if [ -z "$mirror" ]; then
    mirror=$(awk '$1 == "deb" {for (i = 2; i <= NF; i++) if ($i ~ /^[a-z]+:\/\//) {print $i; exit}}' \
      /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null | head -n 1 || true)
  fi
  if [ -z "$mirror" ]; then
    echo "smoke: error: no Debian mirror in this machine's apt sources (/etc/apt/sources.list*);" \
      "add one, or set APIARY_BASE_CACHE to a prebuilt bookworm minbase tarball" >&2
    exit 1
  fi
  root=$(mktemp -d)
  echo "smoke: debootstrap bookworm from $mirror (a few minutes)"
  debootstrap --variant=minbase bookworm "$root" "$mirror" > /tmp/apiary-debootstrap.log 2>&1
  mkdir -p "$(dirname "$base")"
  tar -C "$root" -czf "$base" .
  rm -rf "$root"
fi
podman image exists localhost/debian:bookworm || podman import "$base" debian:bookworm > /dev/null
# The build context is the committed tree (git archive of HEAD), not the working tree,
# so that what is checked is what lands.
ctx=$(mktemp -d)
git archive HEAD | tar -x -C "$ctx"
echo "smoke: podman build of $(git rev-parse --short HEAD)"
podman build --isolation chroot --network host --pull=never -f "$ctx/docker/Dockerfile" -t apiary "$ctx" \
  > /tmp/apiary-podman-build.log 2>&1 || { tail -n 40 /tmp/apiary-podman-build.log; exit 1; }
rm -rf "$ctx"
m=$(podman image mount apiary)
cleanup() {
  umount "$m/tmp" 2> /dev/null || true
  umount "$m/dev/shm" 2> /dev/null || true
  umount "$m/proc" 2> /dev/null || true
  podman image unmount apiary > /dev/null 2>&1 || true
}
trap cleanup EXIT
# The mounted image is read-only: give the run a /proc, a /dev/shm (Fast DDS's SHM
# transport) and a writable /tmp (logs, plan).
mount -t proc proc "$m/proc"
mount -t tmpfs tmpfs "$m/tmp"
mkdir -p "$m/dev/shm"
mount -t tmpfs tmpfs "$m/dev/shm"
echo "smoke: apiary --help and the demo inside the image"
chroot "$m" /opt/apiary/build/bin/apiary --help > /dev/null
chroot "$m" /bin/sh -c 'cd /opt/apiary && build/bin/apiary-demo --domain 45 --planner-arg=--cycles=30 \
  --output /tmp/demo_plan.json --logs /tmp/demo-logs' | tail -n 12
echo "smoke: ok"
