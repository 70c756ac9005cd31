# The network-level positive-real bound (the motor terminals' admittance Y_e of degree <= 4, any
# topology) from every seed (with several seeds, so that the bound is known to be reached reliably).
# configs/pr_bound.yaml (seed 0) and pr_bound_network_seeds.yaml (seeds 1, 2) run the degree-4 rows at
# the bound's own budget (PSO 8 restarts, not nested): without Eq. 15 they reach the best value from 1 of
# 3 seeds (series) and 2 of 3 (parallel). This runs them as configs/pr_bound_nested.yaml runs the strut:
# the nested ladder (degree 1 -> 4, each rung seeded with the rung below), local searches from the lower
# optimum plus a small capacitor-like branch eps*s (optimise.nested_searches), 2 PSO restarts per degree,
# evaluator exact, seeds 0-4, both layouts, with and without Eq. 15.
#
#   make bound                                                 # configs/pr_bound*.yaml
#   suspbench optimise configs/pr_bound_network_nested.yaml    # 20 jobs -> results/pr_bound_network_nested/
name: pr_bound_network_nested

vehicle: paper

suspension:
  layout: series
  network: {positive_real: {degree: 4}}

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

evaluator: exact

optimise:
  method: pso
  seed: 0
  restarts: 2
  nested: true
  nested_searches: [pole_at_infinity]
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: paper

evaluate: []

sweep:
  optimise.seed: [0, 1, 2, 3, 4]
  optimise.constraints: [paper, none]
  suspension.layout: [series, parallel]
