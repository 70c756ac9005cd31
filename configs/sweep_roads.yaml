# Example sweep: the six networks x ISO road classes B-E x three speeds = 72 optimisation jobs.
#
#   suspbench plan configs/sweep_roads.yaml
#   suspbench optimise configs/sweep_roads.yaml --workers 2      # results/sweep_roads/
#
# Each job optimises the network on ITS road (class and speed of the job), then is evaluated on the
# `evaluate` conditions, which override only the speed: they inherit the job's road class.
# Interpretations as in configs/paper.yaml (filtered ISO road, coherence 0, wheelbase delay, literal mF/mH).
name: sweep_roads

vehicle: paper

suspension:
  layout: series
  network: bridge_a
  # `values` left out: each built-in network starts from its Table 2 values (only the evaluation of the
  # un-optimised strut uses them; the optimiser searches the Eq. 16 bounds).

road:
  model: filtered
  class: C
  speed: 20 km/h

optimise:
  method: pso
  seed: 0           # the default PSO (Clerc-Kennedy constriction, 40 particles x 100 iterations)

evaluate:
  - {name: random_20mps, road: {speed: 20 m/s}}
  - {name: pulse_20kmh, pulse: {speed: 20 km/h}}

sweep:                      # cartesian product; the first path varies slowest
  suspension.network: [bridge_a, bridge_b, bridge_c, sp_d, sp_e, sp_f]
  road.class: [B, C, D, E]
  road.speed: [20 km/h, 50 km/h, 72 km/h]   # 72 km/h = 20 m/s, the paper's Tables 3-4 speed
