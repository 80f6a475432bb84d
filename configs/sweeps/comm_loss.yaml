# How much message loss the game-theoretic scheme takes: the 100-drone head-on scenario (two
# negotiation rounds per period, configs/headon.yaml) with independent loss 0 .. 0.5 on the
# predicted trajectories, 5 seeds each, in-process (distributed runs give the same trajectories).
#   build/bin/dronegame sweep configs/sweeps/comm_loss.yaml --out runs/comm_loss
#   /usr/bin/python3 scripts/comm_report.py runs/comm_loss runs/comm_delay docs/img/comm_sweeps.png   (docs/comm.md)
base: ../headon.yaml
set:
  # The README's figures of this sweep were made with the paper scheme in practical mode, before
  # the newton solver became the default (issue 11); drop these two keys to sweep with newton.
  solver.method: paper
  swarm.rounds: 2
seeds: [1, 2, 3, 4, 5]
vary:
  comm.loss: [0, 0.1, 0.2, 0.3, 0.4, 0.5]
