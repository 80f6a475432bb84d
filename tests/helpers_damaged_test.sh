#!/usr/bin/env bash
# `dronegame plot` and `view` on damaged run directories (a killed run, a copy cut short, a
# binary file): a one-line error and exit 2, never a Python traceback; a truncated
# trajectories.csv still plots, without inventing a --times the user did not give.
set -u
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
fail=0
"$bin" run "$src/configs/headon.yaml" --inprocess --out "$tmp/ok" --set scenario.drones=6 --set sim.duration_s=10 > /dev/null 2>&1
damaged() {  # damaged NAME FILE HOW
  rm -rf "$tmp/$1"; cp -r "$tmp/ok" "$tmp/$1"
  case $3 in
    truncate) head -c 50 "$tmp/ok/$2" > "$tmp/$1/$2" ;;
    empty) : > "$tmp/$1/$2" ;;
    binary) head -c 4000 /dev/urandom > "$tmp/$1/$2" ;;
  esac
}
expect2() {  # expect2 CMD DIR
  local out rc
  out=$("$bin" "$1" "$2" 2>&1); rc=$?
  if [ "$rc" -ne 2 ] || grep -q Traceback <<<"$out" || [ "$(wc -l <<<"$out")" -gt 2 ]; then
    echo "FAIL ($1 $2: exit $rc):"; echo "$out" | tail -5; fail=1; return
  fi
  echo "ok: $1 $(basename "$2"): $out"
}
damaged j1 summary.json truncate; expect2 view "$tmp/j1"; expect2 plot "$tmp/j1"
damaged j2 summary.json empty; expect2 view "$tmp/j2"
damaged b1 trajectories.csv binary; expect2 plot "$tmp/b1"; expect2 view "$tmp/b1"
damaged b2 timeseries.csv binary; expect2 plot "$tmp/b2"
rm -rf "$tmp/t"; cp -r "$tmp/ok" "$tmp/t"
head -n 200 "$tmp/ok/trajectories.csv" > "$tmp/t/trajectories.csv"  # a run cut short
out=$("$bin" plot "$tmp/t" 2>&1); rc=$?
if [ "$rc" -ne 0 ] || grep -q -- "--times" <<<"$out"; then echo "FAIL: truncated trajectories: exit $rc"; echo "$out" | tail -3; fail=1
else echo "ok: a truncated trajectories.csv plots"; fi
exit $fail
