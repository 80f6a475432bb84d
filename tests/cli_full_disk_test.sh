#!/usr/bin/env bash
# A full disk (a 2 MB tmpfs as --out, in a mount namespace of the test's own): in-process and
# distributed, the run stops with exit 5 (not "bad input", no abort), names the file and "No
# space left on device", and leaves a summary that says it is incomplete.
set -u
bin=$1; src=$2
if ! unshare -m true 2>/dev/null; then echo "skip: no mount namespaces here"; exit 77; fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
cat > "$tmp/inner.sh" <<INNER
set -u
mount -t tmpfs -o size=2m tmpfs "$tmp/full" || exit 77
fail=0
check() {  # check NAME args...
  local name=\$1; shift
  local out rc
  out=\$("$bin" run "$src/configs/headon.yaml" --out "$tmp/full/\$name" "\$@" 2>&1); rc=\$?
  if [ "\$rc" -ne 5 ]; then echo "FAIL: \$name exit \$rc, want 5"; echo "\$out" | tail -5; fail=1; return; fi
  grep -q "No space left on device\|no space left on device" <<<"\$out" || { echo "FAIL: \$name does not say so"; echo "\$out" | tail -5; fail=1; return; }
  grep -q '"complete": false' "$tmp/full/\$name/summary.json" || { echo "FAIL: \$name summary not incomplete"; fail=1; return; }
  echo "ok: \$name: exit 5, \$(grep -o '[^ ]*: write failed (No space left on device)\|no space left on device' <<<"\$out" | head -1)"
  rm -rf "$tmp/full/\$name"
}
check inprocess --inprocess --set scenario.drones=20 --set sim.duration_s=60 --set monitor.plans_every_s=0.1
check distributed --set scenario.drones=6 --set sim.duration_s=400 --set monitor.plans_every_s=0.1
# A device out of inodes (a tmpfs of INODES, the root taking one): exit 5, the device's failure
# (it was "bad input", exit 2), and the message names what could not be made.
inodes() {  # inodes NAME INODES MESSAGE run-args...
  local name=\$1 n=\$2 want=\$3; shift 3
  mkdir -p "$tmp/\$name"
  mount -t tmpfs -o size=2m,nr_inodes=\$n tmpfs "$tmp/\$name" || exit 77
  local out rc
  out=\$("$bin" run "$src/configs/headon.yaml" --out "$tmp/\$name/x" --set scenario.drones=4 --set sim.duration_s=1 "\$@" 2>&1); rc=\$?
  if [ "\$rc" -eq 5 ] && grep -qF "\$want" <<<"\$out"; then
    echo "ok: \$name: exit 5, \$want"
  else
    echo "FAIL: \$name: exit \$rc, want 5 and '\$want'"; echo "\$out" | tail -3; fail=1
  fi
}
# --out's directory and lock take the last two: the launcher cannot make logs/ there.
inodes few 3 "x/logs: cannot create the directory (No space left on device)"
# One fewer: --out itself is made, its lock cannot be.
inodes fewer 2 "cannot open the directory's lock (No space left on device)" --inprocess
exit \$fail
INNER
mkdir -p "$tmp/full"
unshare -m --propagation private bash "$tmp/inner.sh"
