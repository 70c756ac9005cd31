# The degree-3 and degree-4 network-level positive-real bounds without constraints, nested at the bound's
# own budget (8 PSO restarts per degree) with a third kind of nested search: series from seeds 0-4,
# parallel degree 3 from seeds 0-2 and degree 4 from seed 0.
# configs/pr_bound_network_nested_budget.yaml reaches this row from 4 seeds of 5: seed 2 ends at 4.995466
# against 4.99511. Its degree-2 rung ends at 4.995582 (the degree-1 value; 8 of 8 swarms miss the 4.995497
# basin), and from there neither a capacitor-like eps*s nor an inductor-like eps/s branch, at any of 18
# sizes 1e-4..1, leads to the degree-4 basin. The degree-4 optimum is the degree-2 one with a lightly
# damped zero-pole pair near 121 rad/s (19 Hz), beside the 20.7 Hz mode of the strut's own inerter and
# spring: `resonance` starts local searches from the degree-2 optimum plus a resonant branch
# eps*s/(s^2 + 2*zeta*w*s + w^2) (a series R-L-C across the motor terminals) tuned to each mode of that
# car (README, "Nested searches"). By hand, from seed 2's degree-2 optimum a branch at 19 or 25 Hz ends at
# 4.9951165, and a smoke run (4 particles x 2 iterations) reached 4.9951166 already at degree 3 (degree 1
# plus the branch), against the committed degree-3 bound 4.995497: so the degree-3 rows run here too.
#
#   make bound                                                    # configs/pr_bound*.yaml
#   suspbench optimise configs/pr_bound_network_resonance.yaml    # 14 jobs -> results/pr_bound_network_resonance/
name: pr_bound_network_resonance

vehicle: paper

suspension:
  layout: series
  network: {positive_real: {degree: 4}}

road: {model: filtered, class: C, speed: 20 km/h, coherence: 0, rear_delay: wheelbase}

evaluator: exact

optimise:
  method: pso
  seed: 0
  restarts: 8
  nested: true
  nested_searches: [pole_at_infinity, pole_at_zero, resonance]
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618,
        velocity_clamp: 0.2, boundary: reflect, init: lhs}
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}
  constraints: none

evaluate: []

zip:
  # series: degrees 3 and 4 from seeds 0-4; parallel (reached from every seed already at degree 4,
  # configs/pr_bound_network_nested_budget.yaml): whether the new kind changes anything, degree 3 from
  # seeds 0-2 and degree 4 from seed 0 (a parallel degree-4 job of this ladder takes ~25 min)
  - suspension.network.positive_real.degree: [3, 3, 3, 3, 3, 4, 4, 4, 4, 4, 3, 3, 3, 4]
    suspension.layout: [series, series, series, series, series, series, series, series, series, series,
                        parallel, parallel, parallel, parallel]
    optimise.seed: [0, 1, 2, 3, 4, 0, 1, 2, 3, 4, 0, 1, 2, 0]
