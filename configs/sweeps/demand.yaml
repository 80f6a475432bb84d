# Demand sweep for a fundamental diagram: the head-on scenario (configs/headon.yaml: two fixed
# 5 x 2 x 1 m boxes) with 20 .. 180 drones, i.e. denser and denser groups, 3 seeds each. Every
# run's flow.csv has Edie's density and flow per group and 2 s window in the 2 m region around
# x = 0; `dronegame plot` draws them all in one flow-density picture.
#   build/bin/dronegame sweep configs/sweeps/demand.yaml --out runs/demand
#   build/bin/dronegame plot runs/demand
base: ../headon.yaml
set:
  monitor.flow_window_s: 2
seeds: [1, 2, 3]
vary:
  scenario.drones: [20, 60, 100, 140, 180]
