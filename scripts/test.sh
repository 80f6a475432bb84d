#!/usr/bin/env bash
# The test command: install, build, run every test under CTest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
ctest --test-dir build -j 2 --output-on-failure --timeout 600
