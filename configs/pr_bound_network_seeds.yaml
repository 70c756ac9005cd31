# The network-level positive-real bound (the motor terminals' admittance Y_e of degree <= n, any topology)
# from other seeds (with several seeds, so that the bound is known to be reached reliably). configs/pr_bound.yaml
# runs each network row from seed 0 only; this runs degree 2 (every network with one L and one C: the
# paper's whole class) and degree 4, in both layouts, with and without Eq. 15, from seeds 1 and 2, at the
# bound's own budget (PSO 40 x 100, 8 restarts, not nested). SEARCH.md's seed table gets a row per cell.
#
# evaluator: exact. A candidate of the parallel / Eq. 15 / degree-4 cell (seed 1) has modes whose
# damping is below the eigenvalues' rounding; the exact evaluator gives it an infinite RMS, never the
# clipped 0 that would make it look "feasible" at f = 0 (tests/test_exact_guarantees.py keeps it).
#
#   make bound                                                # configs/pr_bound*.yaml
#   suspbench optimise configs/pr_bound_network_seeds.yaml    # 16 jobs -> results/pr_bound_network_seeds/
name: pr_bound_network_seeds

vehicle: paper

suspension:
  layout: series
  network: {positive_real: {degree: 2}}

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

evaluator: exact

optimise:
  method: pso
  seed: 1
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: paper

evaluate: []

sweep:
  optimise.seed: [1, 2]
  optimise.constraints: [paper, none]
  suspension.layout: [series, parallel]
  suspension.network.positive_real.degree: [2, 4]
