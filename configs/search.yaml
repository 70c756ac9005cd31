# The structure search: every electrical network with one L, one C and at most three R
# (65 of them, `suspbench structures list --elements "L=1,C=1,R=0..3"`), on both strut layouts, at the
# paper's inertance and a small one, with and without the paper's Eq. 15 constraints, each optimised
# on the paper's optimisation road; plus the fair baseline (the best passive strut) and a variant where
# the rear damper c_r is tuned together with the network.
#
#   make search                                       # runs this and writes SEARCH.md
#   suspbench optimise configs/search.yaml            # results/search/
#   suspbench compare results/search --table ranking  # one row per (network, layout, b, constraints)
#   suspbench report search results/search --out SEARCH.md
#
# Interpretations and choices (each one ours):
# - Element bounds: Eq. 16 per kind (R 0..5 kohm, L 0..100 mH, C 0..10 mF, `optimise.kind_bounds`);
#   an enumerated network has no Table 2 values, so nothing is evaluated at given values.
# - The baseline ("best passive strut"): the passive layout k_r || c_r with c_r tuned in 0.1..10 kN*s/m
#   under the same objective and constraints (Smith & Wang's fair comparison). Table 1's c_r = 1.5 kN*s/m
#   lies in that range, so the best passive strut is never worse than Table 1's.
# - The c_r-tuned variant (`optimise.bounds.c` set): the network is judged on what it adds to the best
#   damper, not on what a stiffer damper alone would give.
# - Only the optimisation road is evaluated (`evaluate: []`): the ranking needs the Eq. 13 terms there
#   and nothing else, and the pulse time-domain runs would dominate the run time.
# - The PSO budget is smaller than the paper's 40 x 100 and there is one run per job (no restarts): the
#   optimiser's local polish settles each optimum (README, Optimiser), except in the cell named in the
#   zip below. Rank differences below ~1e-3 deserve a second look (configs/search_de.yaml, SEARCH.md).
name: search

vehicle: paper

suspension:
  layout: series           # swept below
  network: bridge_a        # replaced per job by `structures`

road:                      # the paper's optimisation road (Section 3)
  model: filtered
  class: C
  speed: 20 km/h
  coherence: 0
  rear_delay: wheelbase

optimise:
  method: pso
  seed: 0
  pso: {particles: 20, iterations: 40}
  restarts: 1              # one swarm + the local polish per job (the default 8 is for single studies)
  polish: true
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}   # Eq. 13
  constraints: paper       # swept below

evaluate: []

structures:
  elements: "L=1,C=1,R=0..3"
  baseline: {c: [0.1 kN*s/m, 10 kN*s/m]}

sweep:
  vehicle.b: [308 kg, 30 kg]

zip:
  # layout x constraints x (the network alone | with c_r tuned as well), each with its optimiser budget.
  # The series layout with c_r tuned and no constraints gets the paper's 40 x 100 swarm and 2 restarts:
  # there a 20 x 40 swarm stopped on the tuned-damper plateau (f = 4.63558) for 6-11 of 65 networks that
  # DE takes to 4.6300 (SEARCH.md, second route); 40 x 100 x 2 reaches DE's optimum.
  # The series layout with c_r tuned under Eq. 15 profiles c (`optimise.profile`, an inner 1-D search for
  # every candidate) with 2 restarts: every Eq. 15 term equals passive at Table 1's damper, so the
  # feasible set is a slab across c about 2 % wide (5 of 40,000 random points feasible), which a plain
  # swarm never hit (no feasible point in 31 of 32 jobs where DE found one; 40 x 100 x 4 neither).
  # The budget is not a cell of the ranking (report/ranking.py).
  - suspension.layout: [series, series, series, series, parallel, parallel, parallel, parallel]
    optimise.constraints: [paper, paper, none, none, paper, paper, none, none]
    optimise.bounds.c: [null, [0.1 kN*s/m, 10 kN*s/m], null, [0.1 kN*s/m, 10 kN*s/m],
                        null, [0.1 kN*s/m, 10 kN*s/m], null, [0.1 kN*s/m, 10 kN*s/m]]
    optimise.pso.particles: [20, 20, 20, 40, 20, 20, 20, 20]
    optimise.pso.iterations: [40, 40, 40, 100, 40, 40, 40, 40]
    optimise.restarts: [1, 2, 1, 2, 1, 1, 1, 1]
    optimise.profile: [null, c, null, null, null, null, null, null]
