# The strut-level positive-real bound at three times the restarts (with several seeds, so that the
# bound is known to be reached reliably). At the bound's own budget (configs/pr_bound.yaml and pr_bound_seeds.yaml:
# PSO 40 x 100 with 8 restarts per job) degrees 3 and 4 without constraints end apart by up to 3.7e-3
# from seed to seed, and under Eq. 15 degree 4 by 1e-2 and degree 2 for one seed of five. Here the same
# jobs (static spring kept, nested) run with 24 restarts from seeds 0, 1 and 2. The restarts of a seed are
# the children of SeedSequence(seed), so the 24 contain that seed's 8: a job here can only end at or below
# its 8-restart twin, and the question is whether the seeds then agree.
#
#   suspbench optimise configs/pr_bound_budget.yaml     # 12 jobs -> results/pr_bound_budget/ (~1 h, 2 workers)
#   make bound                                          # pr_bound.yaml, pr_bound_seeds.yaml, then this
#   suspbench report search results/search --out SEARCH.md   # reads every bound folder itself
#
# SEARCH.md's section "Is the positive-real bound reached from any seed?" gives one row per budget.
name: pr_bound_budget

vehicle: paper

suspension:
  layout: {positive_real: {degree: 3, static: spring}}
  network: {positive_real: {degree: 2}}    # unused under a strut-level layout

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

optimise:
  method: pso
  seed: 0
  nested: true
  restarts: 24
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: none          # swept below

evaluate: []

sweep:
  optimise.seed: [0, 1, 2]

zip:   # the strut bounds whose seeds disagree at 8 restarts (SEARCH.md): degree 3 and 4 without
       # constraints, degree 2 and 4 under Eq. 15 (degree 4's nested ladder runs 1-3 again inside the job)
  - optimise.constraints: [none, none, paper, paper]
    suspension.layout.positive_real.degree: [3, 4, 2, 4]
