#!/usr/bin/env bash
# Makes the README's figures of what a run leaves (docs/img/run_*.png, demand_*.png,
# bottleneck_fundamental_diagram.png, viewer.png) with the commands the README shows beside them: a 100-drone head-on run
# in-process, its plots and run browser, a screenshot of the browser in headless Chromium (in a
# network namespace of its own: no network), the demand sweep and the bottleneck demand sweep with
# their plots (~1 min with the newton solver: 44 s on 2026-12-17).
#   bash scripts/readme_figures.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin/dronegame
out=runs/readme
rm -rf "$out"
$bin run configs/headon.yaml --inprocess --out "$out/headon" --replace >/dev/null
$bin plot "$out/headon" --times 8,12,14,17 >/dev/null
$bin view "$out/headon" >/dev/null
page="file://$(pwd)/$out/headon/view.html#t=14&zoom=2.5"
unshare --net sh -c "ip link set lo up && exec chromium --headless --no-sandbox --use-angle=swiftshader \
  --enable-unsafe-swiftshader --disable-dev-shm-usage --user-data-dir=$out/chromium --hide-scrollbars \
  --window-size=1400,800 --virtual-time-budget=8000 --screenshot=$out/viewer.png '$page'" 2>/dev/null
$bin sweep configs/sweeps/demand.yaml --out "$out/demand" --replace >/dev/null
$bin plot "$out/demand" >/dev/null
$bin sweep configs/sweeps/bottleneck_demand.yaml --out "$out/bottleneck_demand" --replace >/dev/null
$bin plot "$out/bottleneck_demand" >/dev/null
mkdir -p docs/img
for f in snapshots_xy snapshots_xz crossings min_distance lanes; do cp "$out/headon/plots/$f.png" "docs/img/run_$f.png"; done
cp "$out/demand/plots/fundamental_diagram.png" docs/img/demand_fundamental_diagram.png
cp "$out/demand/plots/sweep_scenario_drones.png" docs/img/demand_sweep.png
cp "$out/bottleneck_demand/plots/fundamental_diagram.png" docs/img/bottleneck_fundamental_diagram.png
cp "$out/viewer.png" docs/img/viewer.png
ls -la docs/img
