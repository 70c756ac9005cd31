# The structure search: every electrical network with one L, one C and at most three R
# (65 of them, `suspbench structures list --elements "L=1,C=1,R=0..3"`), on both strut layouts, at the
# paper's inertance and a small one, with and without the paper's Eq. 15 constraints, each optimised
# on the paper's optimisation road; plus the fair baseline (the best passive strut) and a variant where
# the rear damper c_r is tuned together with the network.
#
#   make search                                       # runs this study and writes SEARCH.md
#   suspbench plan configs/search.yaml                # every stage of the study and its cost
#   suspbench optimise configs/search.yaml            # every route and round into results/search/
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
#   optimiser's local polish settles each optimum (docs/optimiser.md), except in the cells named in the
#   zip below. Where a second optimiser disagrees by more than 1e-3, the study reruns the network
#   itself (the `routes` section at the end).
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
  objective: &eq13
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

routes:
  # The ranking's own verification (SEARCH.md, "Second route" and "Third route"). A network's objective
  # is published where two independent optimisers reach it: the PSO above (with its polish) and DE.
  # A pair that differs by more than 1e-3 (the size of the differences the ranking discusses), or is
  # feasible by one route only, is rerun by both, from a new seed at a larger budget, for two rounds
  # (each route keeps its best run of a network). What still disagrees goes to a third optimiser with
  # no swarm and no population (multistart local search), which either reaches the lower of the two
  # values to within 1e-4 (that value then has two routes) or is rerun once at a larger budget.
  # The two inertances pose problems with the same tuned parameters: each problem's objective is also
  # evaluated at the other inertance's best point, and a problem that point beats by more than 1e-3 is
  # rerun like a disagreement (two routes can stop on the same plateau).
  tolerance: 1e-3
  confirm: 1e-4
  siblings: [vehicle.b]
  primary:
    name: pso
    rounds:
      - {optimise.restarts: 3}                               # round 1: 3 restarts of the same swarm
      - {optimise.restarts: 3, optimise.pso.particles: 40}   # round 2: 3 restarts of a 40-particle swarm
  checks:
    - name: de
      # scipy's differential evolution with c_r tuned, on the cells where networks beat the best passive
      # strut by PSO (series layout, with and without Eq. 15) and on the parallel layout under Eq. 15,
      # where PSO found no feasible point (a claim of infeasibility needs its second route). DE budget:
      # popsize 10 per dimension, 100 generations, tol 0; the series Eq. 15 cell 20 x d and 300
      # generations (at the smaller budget DE stopped next to the passive plateau, f ~ 5.0, for most
      # networks that the profiled PSO takes to f ~ 4.972). No polish: scipy's polish of a constrained
      # problem is trust-constr on single points (up to 40 s a job), and the comparison is at 1e-3.
      set:
        optimise:
          method: de
          seed: 0
          de: {popsize: 10, maxiter: 100, tol: 0}
          restarts: 1
          polish: false
          objective: *eq13
          constraints: paper
          bounds: {c: [0.1 kN*s/m, 10 kN*s/m]}
        zip:
          - suspension.layout: [series, series, parallel]
            optimise.constraints: [paper, none, paper]
            optimise.de.popsize: [20, 10, 10]
            optimise.de.maxiter: [300, 100, 100]
      rounds:
        - {optimise.restarts: 2, optimise.de: {popsize: 20, maxiter: 300, tol: 0}}
        - {optimise.restarts: 3, optimise.de: {popsize: 40, maxiter: 400, tol: 0}}
  referee:
    name: multistart
    # a scrambled Sobol design of 1024 points, then a local search from each of the 16 best design
    # points that lie 10 % of the cube's diagonal apart (suspbench.optimise.multistart)
    set:
      optimise.method: multistart
      optimise.multistart: {samples: 1024, starts: 16, spacing: 0.1}
      optimise.restarts: 1
      optimise.profile: null
    rounds:
      - {optimise.multistart: {samples: 4096, starts: 32, spacing: 0.1}}
