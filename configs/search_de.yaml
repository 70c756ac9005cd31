# The structure search's second route: the cells where networks beat the best passive strut,
# re-optimised by a different optimiser (scipy's differential evolution, not the PSO and its polish).
# Every network with one L, one C and at most three R, series layout, both inertances, with and without
# Eq. 15, with c_r tuned together with the network; plus the baseline.
#
#   make search                                        # runs configs/search.yaml, this, and SEARCH.md
#   suspbench optimise configs/search_de.yaml          # results/search_de/
#   suspbench report search results/search --crosscheck results/search_de --out SEARCH.md
#
# SEARCH.md's section "Second route" lines each network up with its PSO result and says where the two
# disagree by more than 1e-3 (the size of the differences the ranking discusses).
# Choices (ours): the parallel layout without constraints is left out (no network there beats the best
# passive strut by PSO, by a margin of 0.26 or more in the objective); under Eq. 15 it is in, because
# there PSO found no feasible point for any network (a claim of infeasibility needs its second route);
# the c_r = Table 1 cells are left out (under Eq. 15
# their answer, "none beats passive", has the positive-real bound as its second route, configs/pr_bound.yaml;
# without Eq. 15 every network loses to the tuned damper by 7.8 %). DE budget: popsize 10 per
# dimension, 100 generations, tol 0, ~6,000 evaluations per job (the series Eq. 15 cell: see the zip),
# and no polish: scipy's polish of a constrained problem is trust-constr on single points (up to 40 s a
# job here), and the comparison is at 1e-3, well above what 100 generations leave.
name: search_de

vehicle: paper

suspension:
  layout: series
  network: bridge_a        # replaced per job by `structures`

road:                      # the paper's optimisation road (Section 3)
  model: filtered
  class: C
  speed: 20 km/h
  coherence: 0
  rear_delay: wheelbase

optimise:
  method: de
  seed: 0
  de: {popsize: 10, maxiter: 100, tol: 0}
  restarts: 1
  polish: false
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}   # Eq. 13
  constraints: paper       # swept below
  bounds:
    c: [0.1 kN*s/m, 10 kN*s/m]   # c_r tuned with the network

evaluate: []

structures:
  elements: "L=1,C=1,R=0..3"
  baseline: {c: [0.1 kN*s/m, 10 kN*s/m]}

sweep:
  vehicle.b: [308 kg, 30 kg]

zip:
  # the series Eq. 15 cell at 20 x d per generation and 300 generations (~36,000 evaluations): at the
  # budget below, DE stopped next to the passive plateau (f ~ 5.0) for most networks that the profiled
  # PSO takes to f ~ 4.972 (measured: 82 of 112 networks lower by PSO by more than 1e-3)
  - suspension.layout: [series, series, parallel]
    optimise.constraints: [paper, none, paper]
    optimise.de.popsize: [20, 10, 10]
    optimise.de.maxiter: [300, 100, 100]
