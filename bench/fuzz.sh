#!/usr/bin/env bash
# libFuzzer on the config loader and on the message checks, each for SECONDS (default 60), with
# address and undefined-behaviour sanitizers, in a build of its own (build-fuzz/, clang).
# Crashes land in build-fuzz/crashes/TARGET/ (the script fails then); the corpus grows in
# build-fuzz/corpus/TARGET/ (seeded with the shipped configs).
#   bash bench/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
command -v clang++ > /dev/null || apt-get install -y -q clang libclang-rt-dev > /dev/null
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DDRONEGAME_FUZZ=ON -DBUILD_TESTING=OFF -DDRONEGAME_BUILD_BENCH=OFF \
  -DDRONEGAME_SANITIZE=address,undefined > build-fuzz.log 2>&1 || { cat build-fuzz.log; exit 1; }
ninja -C build-fuzz -j2 config_fuzzer messages_fuzzer >> build-fuzz.log 2>&1 || { tail -30 build-fuzz.log; exit 1; }
mkdir -p build-fuzz/corpus/config_fuzzer build-fuzz/corpus/messages_fuzzer
cp configs/*.yaml build-fuzz/corpus/config_fuzzer/
rc=0
for t in config_fuzzer messages_fuzzer; do
  mkdir -p "build-fuzz/crashes/$t"
  echo "fuzz: $t for ${seconds} s"
  build-fuzz/bin/$t -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -artifact_prefix="build-fuzz/crashes/$t/" "build-fuzz/corpus/$t" > "build-fuzz/$t.log" 2>&1 || rc=1
  grep -E "^#[0-9]+ *DONE|Done [0-9]+ runs|ERROR|SUMMARY" "build-fuzz/$t.log" | tail -3
done
[ "$rc" -eq 0 ] && echo "fuzz: no crash" || echo "fuzz: FAILED (build-fuzz/crashes/)"
exit "$rc"
