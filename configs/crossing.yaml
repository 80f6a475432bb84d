# Crossing flows (method.md section 5): group 0 flies along -y from a box centred at (0, 12.5, 1),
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
  # The group experiments use the paper's table scaling: with the equation as written the
  # proximity gradient is 1/d0 = 10x stiffer and the Jacobi iteration does not converge from a
  # dense start (docs/method-notes.md).
  proximity_gradient: paper_tables
  prediction: euler
  accel_max_mps2: 5
control:
  period_s: 0.1
solver:
  relaxation: 0.02
  tolerance: 1.0e-3
  max_iterations: 150
  warm_start: true
  adaptive_relaxation: true
  max_relaxation: 0.5
  threads: 2           # results do not depend on it
sim:
  duration_s: 40
swarm:
  # Distributed runs (docs/distributed.md): two negotiation rounds of local best responses per
  # control period; 200 drones as 4 planner processes of 50 (one DDS domain on one host holds
  # about 115 participants).
  rounds: 2
  drones_per_process: 50
