# The social force model's repulsion constants (docs/baselines.md, "The social force model's
# constants"): A (strength_mps2) and B (range_m) from the three papers the model comes from or
# this project used before: Helbing, Farkas and Vicsek 2000 (A = 25 m/s^2, B = 0.08 m: the
# default), Helbing and Molnar 1995 (about 7 m/s^2 and 0.3 m), and this project's defaults before
# 2026-12-17 (2 m/s^2, 0.3 m), crossed, on the head-on (100), crossing (200) and bottleneck (100)
# scenarios, fault-free, seeds 1-3: 3 x 6 x 3 = 54 runs, in-process (about 10 s on 2 cores).
#   build/bin/dronegame sweep configs/sweeps/social_force_constants.yaml --out runs/sf_constants --jobs 2
#   /usr/bin/python3 scripts/sweep_report.py runs/sf_constants min_distance_between_groups_m separation_events obstacle_events avg_speed_desired_mps mean_delay_s
base: ../headon.yaml
cases:
  headon100: {scenario.name: headon, scenario.drones: 100}
  crossing200: {scenario.name: crossing, scenario.drones: 200}
  bottleneck100: {scenario.name: bottleneck, scenario.drones: 100}
grid:
  planner.algorithm: [social_force]
  social_force.strength_mps2: [2, 7, 25]
  social_force.range_m: [0.08, 0.3]
seeds: [1, 2, 3]
