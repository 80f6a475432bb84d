#!/usr/bin/env bash
# Installs the Debian packages dronegame needs (scripts/install-deps.sh) and builds into build/.
# Two parallel jobs: the machine has 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j 2
