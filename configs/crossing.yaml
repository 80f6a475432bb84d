# Crossing flows (docs/method.md section 5): group 0 flies along -y from a box centred at (0, 12.5, 1),
# group 1 along -x from a box centred at (12.5, 0, 1); they cross at 90 degrees near the origin.
scenario:
  name: crossing
  drones: 200
  seed: 1
  min_separation_m: 0.2
  altitude_m: 1
  ground: true
game:
  horizon_s: 5
  step_s: 0.1
  alpha: 1
  beta0: 10
  d0_m: 0.1
  beta1: 1
  d1_m: 0.1
  v0_mps: 1
  discount: 0
  # The group experiments use the paper's table scaling, the one that matches its Table 1, so
  # that the one-on-one and group figures share one scaling (with the equation as written the
  # proximity gradient is 1/d0 = 10x stiffer; newton converges with either: README "Group
  # sensitivities", docs/method-notes.md).
  proximity_gradient: paper_tables
  prediction: euler
  accel_max_mps2: 5
control:
  period_s: 0.1
solver:
  # Second-order best responses in Gauss-Seidel sweeps over a colouring of the neighbour graph
  # (docs/method-notes.md item 12), to a Nash gap of `tolerance` (units of the cost J_i) at every
  # control step. `method: paper` selects the paper's relaxed co-state iteration, for which
  # `tolerance` also bounds its co-state residual and the relaxation keys below apply.
  method: newton
  tolerance: 1.0e-3
  max_iterations: 150
  relaxation: 0.02
  warm_start: true
  adaptive_relaxation: true
  max_relaxation: 0.5
  threads: 2           # results do not depend on it
sim:
  duration_s: 40
swarm:
  # Sweeps until converged (in-process and distributed alike; distributed: one negotiation round
  # per colour class of a sweep, about 20 per period here). `rounds: n` caps them at n sweeps.
  rounds: exact
  drones_per_process: 50
