#!/usr/bin/env bash
# Relaxation 0.5 on the one-on-one scenario diverges: no NaN or inf anywhere in the outputs, and
# the summary counts the diverged steps.
set -eu -o pipefail  # (a run's exit code through `| tail`)
bin=$1; src=$2
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
line=$("$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/r" \
  --set solver.method=paper --set solver.relaxation=0.5 --set solver.retries=0 2>/dev/null | tail -n 1)
if grep -qiE 'nan|inf' "$tmp"/r/*.csv "$tmp"/r/summary.json; then
  echo "FAIL: non-finite values in the outputs:"; grep -iE -m3 'nan|inf' "$tmp"/r/*.csv "$tmp"/r/summary.json; exit 1
fi
diverged=$(sed -n 's/.*"diverged_steps": \([0-9]*\).*/\1/p' "$tmp/r/summary.json")
[ -n "$diverged" ] && [ "$diverged" -gt 0 ] || { echo "FAIL: diverged_steps=$diverged"; cat "$tmp/r/summary.json"; exit 1; }
grep -q '"complete": true' "$tmp/r/summary.json"
/usr/bin/python3 "$src/tests/check_run_dir.py" "$tmp/r" > /dev/null  # every file still parses
echo "ok: $diverged diverged steps counted, outputs finite"
# Its drones fly fallbacks where their plans diverged, and the console line says so.
fallbacks=$(sed -n 's/.*"fallback_steps": \([0-9]*\).*/\1/p' "$tmp/r/summary.json")
[ -n "$fallbacks" ] && [ "$fallbacks" -gt 0 ] && grep -q "; $fallbacks steps with a drone flying a fallback" <<<"$line" ||
  { echo "FAIL: no fallback note for $fallbacks fallback steps: $line"; exit 1; }
echo "ok: a run of fallbacks says so on the console"
# A social-force radius of 1e9 m: every repulsion's e^x overflowed, inf x 0 made each command NaN
# and the drones flew constant velocity at every step; capped, the repulsion is a push at the
# speed cap, no step falls back, the outputs stay finite, and the console line names a reactive
# planner's clipped commands and the crossings, not solver counts.
line=$("$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/sf" --set planner.algorithm=social_force \
  --set social_force.radius_m=1e9 --set sim.duration_s=2 2>/dev/null | tail -n 1)
grep -qE "; [0-9]+ of 2 drones crossed their plane; social_force: [0-9]+ drone-steps clipped" <<<"$line" &&
  ! grep -q "fallback" <<<"$line" || { echo "FAIL: the social force's console line: $line"; exit 1; }
grep -q '"fallback_steps": 0' "$tmp/sf/summary.json" || { echo "FAIL: the social force fell back"; exit 1; }
if grep -qiE 'nan|inf' "$tmp"/sf/*.csv "$tmp"/sf/summary.json; then
  echo "FAIL: non-finite values in the social force's outputs"; exit 1
fi
echo "ok: a stiff social force pushes, finite, with no fallback"
# An in-process run says how far it is, and the first control step that does not converge is
# named at once, not only in the summary at the end (v0 = 5 m/s makes the towards-target best
# response cycle; a few iterations keep it quick). A converged run notes nothing.
"$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/cyc" --set sim.duration_s=0.2 \
  --set game.v0_mps=5 --set solver.max_iterations=5 --set solver.max_sweeps=2 2> "$tmp/cyc.err" >/dev/null
grep -q "^dronegame: note: control step 0 (t = 0.0 s) did not converge (Nash gap [0-9.e+]*, above solver.tolerance 1e-06) after " "$tmp/cyc.err" &&
  [ "$(grep -c "did not converge" "$tmp/cyc.err")" -eq 1 ] &&
  grep -q "^dronegame: t    0.2 / 0.2 s simulated | unconverged steps: 2 | " "$tmp/cyc.err" ||
  { echo "FAIL: the unconverged steps are not said as the run goes:"; cat "$tmp/cyc.err"; exit 1; }
"$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/conv" --set sim.duration_s=1 2> "$tmp/conv.err" >/dev/null
! grep -q "did not converge" "$tmp/conv.err" && ! grep -q "dronegame: note:" "$tmp/conv.err" && grep -q "^dronegame: t    1.0 / 1.0 s simulated | unconverged steps: 0 | " "$tmp/conv.err" ||
  { echo "FAIL: a converged run's progress:"; cat "$tmp/conv.err"; exit 1; }
# The paper scheme's budget ends on its co-state residual, its gap below the tolerance: not said
# to be above it.
"$bin" run "$src/configs/oneonone.yaml" --inprocess --out "$tmp/pap" --set sim.duration_s=0.2 \
  --set solver.method=paper --set solver.max_iterations=150 --set solver.tolerance=1e-3 2> "$tmp/pap.err" >/dev/null
grep -q "^dronegame: note: control step 0 (t = 0.0 s) did not converge within its iteration budget (solver.tolerance 0.001)" "$tmp/pap.err" ||
  { echo "FAIL: the paper scheme's unconverged step:"; cat "$tmp/pap.err"; exit 1; }
echo "ok: an in-process run's progress names its unconverged steps as they come"
