# One-on-one head-on (docs/method.md section 5): two drones 10 m apart at z = 1, flying at v0 towards
# each other's start, start positions perturbed in x and y so the symmetry breaks.
# Every key and its meaning, unit and range: docs/config.md.
scenario:
  name: oneonone
  drones: 2
  seed: 1
  start_distance_m: 10
  perturbation_m: 0.05
  altitude_m: 1
  ground: true
game:
  horizon_s: 5        # T
  step_s: 0.1         # h
  alpha: 1
  beta0: 10
  d0_m: 0.1           # R
  beta1: 1
  d1_m: 0.1
  v0_mps: 1
  discount: 0
  proximity_gradient: as_written
  prediction: euler
  accel_max_mps2: .inf   # the paper's unbounded acceleration
control:
  period_s: 0.1
solver:
  method: newton        # or paper: the paper's relaxed co-state iteration (docs/method-notes.md)
  tolerance: 1.0e-6     # Nash gap at every control step [units of J_i]; paper: co-state residual too
  max_iterations: 2000
  relaxation: 0.02      # paper only
  warm_start: true
sim:
  duration_s: 12
swarm:
  rounds: exact         # distributed runs reproduce the in-process run exactly
