# The strut-level positive-real bound from other seeds (with several seeds, so that the bound is known to be reached
# reliably). The same jobs as the strut rows of configs/pr_bound.yaml (static spring kept, nested, degree
# 1-4, with and without Eq. 15, PSO 40 x 100 with 8 restarts), run again from seeds 1 to 4; seed 0 is
# configs/pr_bound.yaml itself. Only the optimisation road is evaluated (evaluate: []): the question is
# the optimum, not its time-domain response.
#
#   make bound                                            # configs/pr_bound.yaml, then this
#   suspbench optimise configs/pr_bound_seeds.yaml        # 32 jobs -> results/pr_bound_seeds/
#   suspbench report search results/search --out SEARCH.md   # reads every bound folder itself
#
# SEARCH.md's section "Is the positive-real bound reached from any seed?" lines the seeds up; the
# ranking's reference rows take the best seed of each bound.
name: pr_bound_seeds

vehicle: paper

suspension:
  layout: {positive_real: {degree: 1, static: spring}}
  network: {positive_real: {degree: 2}}    # unused under a strut-level layout

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

optimise:
  method: pso
  seed: 0
  nested: true
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: paper

evaluate: []

sweep:
  optimise.seed: [1, 2, 3, 4]
  optimise.constraints: [paper, none]
  suspension.layout.positive_real.degree: [1, 2, 3, 4]
