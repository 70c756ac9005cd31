# The network-level positive-real bound in series, with the exact evaluator's guard against a nearly
# shorted port: a member with a mode above exact.FAST_POLE_LIMIT (1e10 rad/s) is evaluated on the dense
# grid (README, "Evaluators"). Without it one of the five degree-3 ladders without constraints (configs/
# pr_bound_network_resonance.yaml, seed 1) ended on the modal sum's artefact there, 4.771492 against 5 on
# the grid. Here the same ladder (8 PSO restarts per degree, all three nested-search kinds) runs with the guard:
# degree 3 without constraints and degree 4 under Eq. 15, seeds 0-4.
#
#   make bound                                                   # configs/pr_bound*.yaml
#   suspbench optimise configs/pr_bound_network_guarded.yaml     # 10 jobs -> results/pr_bound_network_guarded/
name: pr_bound_network_guarded

vehicle: paper

suspension:
  layout: series
  network: {positive_real: {degree: 3}}

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

evaluator: exact

optimise:
  method: pso
  seed: 0
  restarts: 8
  nested: true
  nested_searches: [pole_at_infinity, pole_at_zero, resonance]
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: none

evaluate: []

zip:
  - suspension.network.positive_real.degree: [3, 3, 3, 3, 3, 4, 4, 4, 4, 4]
    optimise.constraints: [none, none, none, none, none, paper, paper, paper, paper, paper]
    optimise.seed: [0, 1, 2, 3, 4, 0, 1, 2, 3, 4]
