# The positive-real bound: the best objective over ALL passive networks of McMillan degree <= n.
#
#   suspbench optimise configs/pr_bound.yaml        # 28 jobs -> results/pr_bound/
#   suspbench compare results/pr_bound
#
# Every RLC network (any topology, any number of resistors) has a positive-real (PR) admittance, and every
# PR function is realisable by one (Bott-Duffin). So the optimum over every PR admittance of degree <= n
# bounds every network of degree <= n: for n = 2 every network with one L and one C (the paper's class).
#
# - suspension.network {positive_real: {degree: n}}: the optimiser tunes the motor-terminal admittance
#   Y_e(s) itself (the mechatronic element is K*Y_e through the motor/winding path), in the paper's
#   series and parallel layouts. Degree 0 is a pure resistor.
# - suspension.layout {positive_real: {degree: n}}: the whole rear strut's admittance Y(s) (k, c, b and
#   the network together, no ball screw): what ANY passive rear strut of degree <= n could do on this car.
#   The passive k || c strut has degree 1; the series layout with a degree-2 network has degree 4.
#   With `static: spring` the strut keeps the car's rear spring k_r (Y = k_r/s + a PR part of degree
#   n - 1): it carries the car's weight. The default (`static: free`, every PR Y(s)) is not run here:
#   its optima drop the static stiffness (no pole of Y at s = 0), which the stationary RMS does not
#   penalise, and at degree 3 (no constraints) it reached f = 3.167 with K(s) = s*Y(s) ~ s^2 at s = 0, a
#   body mode with no stiffness that the evaluator cannot see (README, the static spring).
# - Element bounds (optimise.bounds, Eq. 16) do not apply to the family; see physics/positive_real.py for
#   the search coordinates (Hurwitz factors + a constant shift; every candidate tested exactly).
# - The conditions are the paper's: PSO on ISO class C at 20 km/h, with (paper) and without (none) Eq. 15.
name: pr_bound

vehicle: paper

suspension:
  layout: series
  network: {positive_real: {degree: 2}}

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

pulse: {shape: cosine, height: 50 mm, length: 5 m, speed: 20 km/h, settle: 3 s}

optimise:
  method: pso
  seed: 0
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: paper

evaluate:
  - {name: random_20mps, road: {speed: 20 m/s}}
  - {name: random_20kmh, road: {speed: 20 km/h}}
  - {name: pulse_20kmh, pulse: {speed: 20 km/h}}

sweep:
  optimise.constraints: [paper, none]

zip:
  # network family in both layouts (degree 0..4), then the strut-level family with the car's rear spring
  # k_r kept as its static stiffness (static: spring, degree 1..4; degree 1 is k_r || c with c free, the
  # tuned damper). The strut rows are nested (optimise.nested: degree n's first run is seeded with the
  # degree n - 1 optimum, so the bound cannot rise with the degree). The network entry is unused under a
  # strut-level layout.
  - suspension.layout: [series, series, series, series, series,
                        parallel, parallel, parallel, parallel, parallel,
                        {positive_real: {degree: 1, static: spring}},
                        {positive_real: {degree: 2, static: spring}},
                        {positive_real: {degree: 3, static: spring}},
                        {positive_real: {degree: 4, static: spring}}]
    suspension.network.positive_real.degree: [0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 1, 2, 3, 4]
    optimise.nested: [false, false, false, false, false, false, false, false, false, false,
                      true, true, true, true]
