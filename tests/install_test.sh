#!/usr/bin/env bash
# `cmake --install` gives a relocatable prefix: installed into a temporary prefix, then moved
# elsewhere, the installed `dronegame run` works from another directory (in-process and
# distributed, with its own DDS profiles), and its plot helper and shipped configs come along.
set -eu
build=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup "$tmp"' EXIT
shm_list > "$tmp/shm.before"
cmake --install "$build" --prefix "$tmp/first" > "$tmp/install.log"
mv "$tmp/first" "$tmp/prefix"  # relocated: nothing may point at where it was installed
p=$tmp/prefix
for f in bin/dronegame bin/dronegame-world bin/dronegame-planner bin/dronegame-monitor \
         share/dronegame/dds/loopback.xml share/dronegame/dds/qos.xml share/dronegame/plot.py \
         share/dronegame/view.py share/dronegame/configs/headon.yaml \
         share/dronegame/configs/sweeps/table1.yaml share/doc/dronegame/method.md \
         share/dronegame/scripts/table1_report.py share/dronegame/scripts/run_files.py \
         share/dronegame/scripts/slurm_sweep.sh \
         share/doc/dronegame/img/baselines.png; do
  [ -e "$p/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
mkdir "$tmp/elsewhere"; cd "$tmp/elsewhere"
cfg=$p/share/dronegame/configs/headon.yaml
"$p/bin/dronegame" run "$cfg" --inprocess --out inproc --set scenario.drones=6 --set sim.duration_s=3 > inproc.log 2>&1 ||
  { echo "FAIL: installed in-process run"; cat inproc.log; exit 1; }
"$p/bin/dronegame" run "$cfg" --out dist --set scenario.drones=6 --set sim.duration_s=3 > dist.log 2>&1 ||
  { echo "FAIL: installed distributed run"; cat dist.log; tail -n 5 dist/logs/*; exit 1; }
grep -q '"complete": true' dist/summary.json
# The children were the installed ones.
grep -q "$p/bin/dronegame-world" dist/logs/processes.csv ||
  { echo "FAIL: the world was not started from the prefix"; cat dist/logs/processes.csv; exit 1; }
cmp inproc/trajectories.csv dist/trajectories.csv
"$p/bin/dronegame" plot dist > plot.log 2>&1 || { echo "FAIL: installed plot"; cat plot.log; exit 1; }
ls dist/plots/*.png > /dev/null
"$p/bin/dronegame" view dist > view.log 2>&1 && [ -s dist/view.html ] || { echo "FAIL: installed view"; cat view.log; exit 1; }
# The installed report helpers run (they import run_files.py from beside them).
/usr/bin/python3 "$p/share/dronegame/scripts/run_report.py" dist > report.log 2>&1 ||
  { echo "FAIL: installed run_report.py"; cat report.log; exit 1; }
echo "ok: installed prefix runs from $tmp/elsewhere, in-process == distributed"
cd /; assert_clean "$tmp" "$tmp/shm.before"
