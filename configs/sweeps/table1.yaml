# The paper's Table 1: one-on-one minimum distance against T, R (d0) and beta0, one at a time with
# the others at the defaults (T = 5, R = 0.1, beta0 = 10), for both proximity-gradient scalings,
# over three seeds of the start perturbation, with both solvers: newton (the default) and the
# paper's relaxed co-state iteration.
#   build/bin/dronegame sweep configs/sweeps/table1.yaml --out runs/table1
#   /usr/bin/python3 scripts/table1_report.py runs/table1/table.csv   (the tables of docs/table1.md,
#   which adds the settings and the reading around them)
base: ../oneonone.yaml
seeds: [1, 2, 3]
set:
  # paper: the fixed point does not depend on the relaxation; at T = 10 the default 0.02 cycles
  # without converging, 0.01 gets closer (newton ignores both keys).
  solver.relaxation: 0.01
  solver.max_iterations: 5000
grid:
  game.proximity_gradient: [as_written, paper_tables]
  solver.method: [newton, paper]
vary:
  game.horizon_s: [2.5, 5, 10]
  game.d0_m: [0.05, 0.1, 0.2]
  game.beta0: [1, 10, 100]
