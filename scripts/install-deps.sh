#!/usr/bin/env bash
# Installs everything dronegame needs to build, test, plot and view: Debian 12's packages, and
# three.js from the npm registry into viewer/node_modules (the version viewer/package-lock.json pins).
# Safe to run twice: apt-get skips what is already there; nothing else is touched.
set -euo pipefail

PKGS=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  cyclonedds-dev cyclonedds-tools
  python3 python3-matplotlib python3-numpy python3-yaml
  iproute2 nftables procps
  chromium util-linux
)
# Node.js and npm for the viewer's front-end library (three.js from the npm registry): the
# machine's own when present, Debian's otherwise.
command -v npm >/dev/null 2>&1 || PKGS+=(nodejs npm)

missing=()
for p in "${PKGS[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PKGS[@]} packages present"
else
  echo "install-deps: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# three.js for `dronegame view`, at the version viewer/package-lock.json pins.
viewer="$(dirname "$0")/../viewer"
if [ ! -f "$viewer/node_modules/three/build/three.min.js" ]; then
  echo "install-deps: npm ci in viewer/ (three.js)"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error)
fi
echo "install-deps: done"
