# The degree-4 network-level positive-real bound without constraints, nested, at the bound's own budget
# (8 PSO restarts per degree), from seeds 0-4, both layouts. configs/pr_bound_network_nested.yaml runs the
# ladder at 2 restarts per degree: at the network level its lower rungs then end above the degree-3
# optimum (parallel: 5.7509 against 5.72299 at 8 restarts), and the degree-4 rung seeded with them ends in
# the 5.7205 basin. This asks whether the ladder reaches the best degree-4 value when its rungs are run
# at the budget of configs/pr_bound.yaml, with local searches from the lower optimum plus a small
# capacitor-like branch eps*s (pole_at_infinity) and plus a small inductor eps/s (pole_at_zero): from the
# committed degree-3 optimum (5.72299, parallel) a search from the inductor branch ends at 5.712934, below
# every committed degree-4 run, and in series one from the capacitor branch at 4.995111. Under Eq. 15
# the network rows are reached from every seed already (SEARCH.md), so only the rows without
# constraints run here.
#
#   make bound                                                        # configs/pr_bound*.yaml
#   suspbench optimise configs/pr_bound_network_nested_budget.yaml    # 10 jobs -> results/pr_bound_network_nested_budget/
name: pr_bound_network_nested_budget

vehicle: paper

suspension:
  layout: series
  network: {positive_real: {degree: 4}}

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

evaluator: exact

optimise:
  method: pso
  seed: 0
  restarts: 8
  nested: true
  nested_searches: [pole_at_infinity, pole_at_zero]
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: none

evaluate: []

sweep:
  optimise.seed: [0, 1, 2, 3, 4]
  suspension.layout: [series, parallel]
