# Demand sweep through a narrow passage, for the congested branch of the fundamental diagram:
# the bottleneck scenario (configs/bottleneck.yaml: head-on groups through the gap between two
# cylinders) with the gap narrowed to 0.3 m and 20 .. 100 drones, 2 seeds each. Five 2 m cells
# along each group's direction of travel (x from -5 to 5 m) and 2 s windows: the queue upstream
# of the gap shows as high density at low speed (flow.csv, `dronegame plot`).
#   build/bin/dronegame sweep configs/sweeps/bottleneck_demand.yaml --out runs/bottleneck_demand
#   build/bin/dronegame plot runs/bottleneck_demand
base: ../bottleneck.yaml
set:
  scenario.passage_m: 0.3
  monitor.flow_window_s: 2
  monitor.flow_cells: 5
  sim.duration_s: 40
seeds: [1, 2]
vary:
  scenario.drones: [20, 60, 100]
