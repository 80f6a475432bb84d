# How much delay the scheme takes: the 100-drone head-on scenario with a constant delay of
# 0 .. 1 s on the predicted trajectories (a late prediction is used shifted to the current time;
# comm.max_age_s = 1 s), 5 seeds each, in-process.
#   build/bin/dronegame sweep configs/sweeps/comm_delay.yaml --out runs/comm_delay
#   /usr/bin/python3 scripts/comm_report.py runs/comm_loss runs/comm_delay docs/img/comm_sweeps.png   (docs/comm.md)
base: ../headon.yaml
set:
  # The README's figures of this sweep were made with the paper scheme in practical mode, before
  # the newton solver became the default (issue 11); drop these two keys to sweep with newton.
  solver.method: paper
  swarm.rounds: 2
seeds: [1, 2, 3, 4, 5]
vary:
  comm.delay_s: [0, 0.1, 0.2, 0.4, 0.7, 1.0]
