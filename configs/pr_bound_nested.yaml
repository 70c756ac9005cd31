# The strut-level positive-real bound, degree 4, from every seed (with several seeds, so that the
# bound is known to be reached reliably). configs/pr_bound_seeds.yaml's nested PSO reaches the degree-4 Eq. 15 row
# (4.838402) from 1 seed in 5, and multistart (pr_bound_multistart.yaml) from 1 in 3. Its optimum is the
# degree-3 optimum plus a small parallel inerter-like branch (a pole at infinity: b = 2.7 kg), a basin
# the swarm seeded with the degree-3 optimum (through a cancelled factor) rarely finds.
#
# Two changes, both options (the committed runs keep theirs):
#   optimise.nested_searches  local searches from the degree-(n-1) optimum plus a small inerter-like
#                             branch eps*s, at three sizes (suspbench.optimise.job.NESTED_FRACTIONS), at
#                             every degree of the nested ladder;
#   evaluator: exact          members whose strut realisation the modal sum cannot vouch for (poles
#                             spanning many decades: a large branch with a fast pole) re-evaluated on a
#                             dense grid. Without it a local search from the inerter branch found
#                             4.826404, an artefact (the dense grid gives 4.831329, infeasible).
# Only 2 PSO restarts per degree: the searches, not the swarm budget, are what is tested here.
#
#   make bound                                         # configs/pr_bound*.yaml
#   suspbench optimise configs/pr_bound_nested.yaml    # 10 jobs -> results/pr_bound_nested/
name: pr_bound_nested

vehicle: paper

suspension:
  layout: {positive_real: {degree: 4, static: spring}}
  network: {positive_real: {degree: 2}}    # unused under a strut-level layout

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
