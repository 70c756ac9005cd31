# The positive-real bound: the best objective over ALL passive networks of McMillan degree <= n.
#
#   suspbench plan configs/bound.yaml               # every stage and its cost
#   suspbench optimise configs/bound.yaml           # -> results/bound/ (every route and round)
#   suspbench report bound results/bound --out BOUND.md
#
# Every RLC network (any topology, any number of resistors) has a positive-real (PR) admittance, and every
# PR function is realisable by one (Bott-Duffin). So the optimum over every PR admittance of degree <= n
# bounds every network of degree <= n: for n = 2 every network with one L and one C (the paper's class).
#
# - suspension.network {positive_real: {degree: n}}: the optimiser tunes the motor-terminal admittance
#   Y_e(s) itself (the mechatronic element is K*Y_e through the motor/winding path), in the paper's
#   series and parallel layouts. Degree 0 is a pure resistor.
# - suspension.layout {positive_real: {degree: n, static: spring}}: the whole rear strut's admittance
#   Y(s) = k_r/s + a PR part of degree n - 1 (k, c, b and the network together, no ball screw), with the
#   car's rear spring k_r kept as its static stiffness (it carries the car's weight): what ANY passive
#   rear strut of degree <= n could do on this car. Degree 1 is k_r || c with c free, the tuned damper.
#   Without the static spring (`static: free`) the optima drop the static stiffness, which the
#   stationary RMS does not penalise (docs/bound.md).
# - The search strategy is the optimiser's default for a PR family: the nested ladder (degree n's first
#   run starts from the degree n - 1 optimum, so the bound cannot rise with the degree; the rungs are
#   shared by the jobs of one folder) and, from the lower optimum, local searches with a small branch
#   added: an inerter-like pole at infinity, a spring-like pole at zero (network level only) and a
#   resonant branch tuned to each mode of the car (docs/bound.md).
# - Element bounds (optimise.bounds, Eq. 16) do not apply to the family; see physics/positive_real.py for
#   the search coordinates (Hurwitz factors + a constant shift; every candidate tested exactly).
# - The conditions are the paper's: PSO on ISO class C at 20 km/h, with (paper) and without (none) Eq. 15.
name: bound

vehicle: paper

suspension:
  layout: series
  network: {positive_real: {degree: 2}}

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

evaluator: exact

optimise:
  method: pso
  seed: 0
  restarts: 8
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}   # Eq. 13
  constraints: paper

evaluate: []

sweep:
  optimise.constraints: [paper, none]

zip:
  # the network family in both layouts (degree 0..4), then the whole strut with the static spring
  # (degree 1..4); the network entry is unused under a strut-level layout
  - suspension.layout: [series, series, series, series, series,
                        parallel, parallel, parallel, parallel, parallel,
                        {positive_real: {degree: 1, static: spring}},
                        {positive_real: {degree: 2, static: spring}},
                        {positive_real: {degree: 3, static: spring}},
                        {positive_real: {degree: 4, static: spring}}]
    suspension.network.positive_real.degree: [0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 1, 2, 3, 4]

routes:
  # A bound is published where the seeds agree: the same PSO from seeds 0, 1 and 2, each a whole job at
  # the bound's budget (8 restarts, the polish, the nested ladder and its searches). A problem on which
  # two seeds differ by more than 1e-3, or are feasible by one seed only, is rerun by every seed from a
  # new seed with three times the restarts. What still disagrees goes to a second optimiser with no swarm
  # (multistart local search: a scrambled Sobol design, then local searches from its best points, the
  # same ladder), which either reaches the lowest value to within 1e-4 (that value then has two routes)
  # or runs once more at a larger budget. BOUND.md counts, per row, the seeds that reached the bound.
  tolerance: 1e-3
  confirm: 1e-4
  primary:
    name: seed0
    rounds:
      - {optimise.restarts: 24}
  checks:
    - name: seed1
      set: {optimise.seed: 1}
      rounds:
        - {optimise.restarts: 24}
    - name: seed2
      set: {optimise.seed: 2}
      rounds:
        - {optimise.restarts: 24}
  referee:
    name: multistart
    set: {optimise.method: multistart, optimise.restarts: 1}
    rounds:
      - {optimise.multistart.samples: 4096, optimise.multistart.starts: 32}
