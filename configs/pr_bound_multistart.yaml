# The strut-level positive-real bound by a second route (with several seeds, so that the bound is known to be reached
# reliably). The strut row of configs/pr_bound.yaml that PSO does not reach from every seed even at 24
# restarts, degree 4 under Eq. 15 (static spring kept, nested: each degree's run starts from the optimum of
# the degree below), optimised by multistart local search instead of PSO (suspbench.optimise.multistart: a
# scrambled Sobol design of 2048 points, then local searches from its 16 best, well-spaced points), from
# seeds 0 to 2.
#
#   make bound                                            # configs/pr_bound*.yaml, this one last
#   suspbench optimise configs/pr_bound_multistart.yaml   # 3 jobs -> results/pr_bound_multistart/
#   suspbench report search results/search --out SEARCH.md   # reads every bound folder itself
#
# SEARCH.md's section "Is the positive-real bound reached from any seed?" has a row per method and budget.
name: pr_bound_multistart

vehicle: paper

suspension:
  layout: {positive_real: {degree: 4, static: spring}}
  network: {positive_real: {degree: 2}}    # unused under a strut-level layout

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

optimise:
  method: multistart
  seed: 0
  nested: true
  restarts: 1
  multistart: {samples: 2048, starts: 16, spacing: 0.1}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: paper         # Eq. 15

evaluate: []

sweep:
  optimise.seed: [0, 1, 2]
