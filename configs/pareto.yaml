# Pareto fronts: against a damper tuned for the same trade-off, what can any passive rear strut give?
# Two-objective fronts on the paper's car (series layout, b = 308 kg): body acceleration against the
# rear dynamic tyre load and against the rear suspension working space, and the ISO 2631-1 W_k-weighted
# body acceleration against the rear tyre load; on the paper's optimisation road (class C, 20 km/h) and
# on class C at 20 m/s. One front per structure:
# - the passive strut k_r || c_r with c_r tuned (the reference curve of every panel);
# - the paper's six networks with c_r tuned together with the network;
# - the five best networks of the structure search (series, b = 308 kg, no constraints, c_r tuned), read
#   from its results folder by `structures.best_of` (those that are paper networks appear once);
# - the whole rear strut as a positive-real admittance with the static spring kept, degree 2 and 3: no
#   passive rear strut of that degree lies below its front (the bound).
#
#   make pareto                                         # runs this study and writes PARETO.md
#   suspbench plan configs/pareto.yaml                  # its stages and their cost
#   suspbench optimise configs/pareto.yaml              # anchors, epsilon points, NSGA-II, reruns
#   suspbench compare results/pareto --table front      # one row per front point
#   suspbench plot results/pareto --kind front          # the figure
#   suspbench report pareto results/pareto --out PARETO.md
#
# Interpretations and choices (each one ours):
# - epsilon-constraint fronts (optimise.front): 9 limits of the limited metric, evenly spaced from its
#   least value over the structure to its value at the structure's least minimised metric; each point is
#   a PSO + polish run; NSGA-II (pymoo) is the second route, and a point it beats by more than 1e-3 is
#   rerun with twice the budget, as is a point that another run of its own structure beats. A structure that puts fewer than half its limits in the damper's range
#   (a stiff positive-real family reaches limits far beyond it) is also solved at the damper's limits
#   (optimise.front.span: baseline), so that the bound is drawn where it is compared with the damper.
# - No Eq. 15 constraints: a front is itself the trade-off; Eq. 15 would pin every term to passive.
# - Element bounds: Eq. 16 per kind for the networks (optimise.kind_bounds), c_r in 0.1..10 kN*s/m; the
#   positive-real struts have no element bounds (their coefficients are the search space).
# - The "best" networks of the search are those with the lowest Eq. 13 objective in that cell: a choice
#   by the paper's objective, not by any one front.
name: pareto

vehicle: paper

suspension:
  layout: series
  network: bridge_a          # replaced per job by `structures`

road:                        # the paper's optimisation road (Section 3); the speed is swept below
  model: filtered
  class: C
  speed: 20 km/h
  coherence: 0
  rear_delay: wheelbase

evaluator: exact

optimise:
  method: pso
  seed: 0
  restarts: 1
  polish: true
  pso: {particles: 40, iterations: 100}
  bounds: {c: [0.1 kN*s/m, 10 kN*s/m]}
  constraints: none
  front:
    minimise: body_acc       # swept below
    limit: dtl_rr
    points: 9
    nsga2: {population: 64, generations: 100}
    tolerance: 1e-3
    rounds: 1
    span: baseline           # a strut whose own levels miss the damper's range gets the damper's levels too

evaluate: []

structures:
  networks: [bridge_a, bridge_b, bridge_c, sp_d, sp_e, sp_f]
  best_of: {study: results/search, count: 5, layout: series, b: 308 kg, constraints: none, c_r: tuned}
  baseline: {c: [0.1 kN*s/m, 10 kN*s/m]}
  struts:
    - {positive_real: {degree: 2, static: spring}}
    - {positive_real: {degree: 3, static: spring}}

sweep:
  road.speed: [20 km/h, 20 m/s]

zip:
  - optimise.front.minimise: [body_acc, body_acc, body_acc_wk]
    optimise.front.limit: [dtl_rr, sws_rr, dtl_rr]
