# The game against the reactive baselines (issue 12): ORCA and the social force model on the
# head-on scenario at 100 and 200 drones, crossing flows at 200 and the bottleneck at 100,
# fault-free, with loss 0.2 and with a 0.5 s delay, 5 seeds each: 4 x 3 x 3 x 5 = 180 runs,
# in-process (6.7 min with --jobs 2 on 2 cores on 2026-12-18, docs/baselines.md; the game's
# 200-drone runs dominate).
#   build/bin/dronegame sweep configs/sweeps/baselines.yaml --out runs/baselines
#   (or in shards over a cluster: scripts/slurm_sweep.sh, then dronegame merge)
base: ../headon.yaml
cases:
  headon100: {scenario.name: headon, scenario.drones: 100}
  headon200: {scenario.name: headon, scenario.drones: 200}
  crossing200: {scenario.name: crossing, scenario.drones: 200}
  bottleneck100: {scenario.name: bottleneck, scenario.drones: 100}
grid:
  planner.algorithm: [game, orca, social_force]
vary:
  comm.loss: [0, 0.2]
  comm.delay_s: [0.5]
seeds: [1, 2, 3, 4, 5]
