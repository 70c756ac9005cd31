# The network-level positive-real bound rows that configs/pr_bound.yaml runs from seed 0 only, and no other
# config from any other seed: degrees 1 and 3, in both layouts, with and without Eq. 15, from seeds 0, 1
# and 2 (with several seeds, so that the bound is known to be reached reliably), at the bound's own budget (PSO
# 40 x 100, 8 restarts, not nested: the budget of the seed-0 runs). Degrees 2 and 4 run from other seeds in
# configs/pr_bound_network_seeds.yaml; degree 0 is the best pure resistor (a closed-form check, tests).
#
# evaluator: exact (README, "Evaluators"): a member with a mode above 1e10 rad/s (a nearly shorted port,
# where the modal sum is too optimistic) is evaluated on the dense grid, so no run can end on that
# artefact.
#
#   make bound                                                        # configs/pr_bound*.yaml
#   suspbench optimise configs/pr_bound_network_seeds_guarded.yaml    # 24 jobs -> results/pr_bound_network_seeds_guarded/
name: pr_bound_network_seeds_guarded

vehicle: paper

suspension:
  layout: series
  network: {positive_real: {degree: 1}}

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

evaluator: exact

optimise:
  method: pso
  seed: 0
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: paper

evaluate: []

sweep:
  suspension.network.positive_real.degree: [1, 3]
  suspension.layout: [series, parallel]
  optimise.constraints: [paper, none]
  optimise.seed: [0, 1, 2]
