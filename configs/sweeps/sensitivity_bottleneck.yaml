# The bottleneck sensitivities of issue 11 with the newton solver: T, R (d0) and beta0 one at a time
# (the others at docs/method.md's defaults T = 5, R = 0.1, beta0 = 10), for both proximity-gradient
# scalings, 100 drones, seed 1; the figure of merit is the minimum distance between the groups.
#   build/bin/dronegame sweep configs/sweeps/sensitivity_bottleneck.yaml --out runs/sensitivity_bottleneck
#   /usr/bin/python3 scripts/sensitivity_report.py runs/sensitivity_headon runs/sensitivity_crossing runs/sensitivity_bottleneck
base: ../bottleneck.yaml
seeds: [1]
set:
  scenario.drones: 100
  solver.method: newton
  swarm.rounds: exact
grid:
  game.proximity_gradient: [as_written, paper_tables]
vary:
  game.horizon_s: [2.5, 5, 10]
  game.d0_m: [0.05, 0.1, 0.2]
  game.beta0: [1, 10, 100]
