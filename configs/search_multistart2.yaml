# The third route's second round: multistart local search, from a new seed at a larger budget, on
# the disagreements of PSO and DE that the first round (configs/search_multistart.yaml) did not resolve
# (it did not reach the lower of the two values within 1e-4). Same problem; a Sobol design of 4096 points
# and 32 local searches (first round: 1024 and 16). Results in results/search_multistart2/; the report
# merges both rounds (`--third` twice; each network keeps its best run). The list (tests/test_search_results.py
# checks that it is still this one):
#
#   python -c "from suspbench.report.search_crosscheck import unresolved; \
#              print(unresolved(['results/search', 'results/search_recheck', 'results/search_recheck2'], \
#                               ['results/search_de', 'results/search_de_recheck', \
#                                'results/search_de_recheck2'], ['results/search_multistart']))"   # 10 pairs
#
#   make search        # the first pass, the rechecks, both rounds of the third route, then SEARCH.md
name: search_multistart2

vehicle: paper

suspension:
  layout: series
  network: bridge_a        # replaced per job below

road:                      # the paper's optimisation road (Section 3)
  model: filtered
  class: C
  speed: 20 km/h
  coherence: 0
  rear_delay: wheelbase

optimise:
  method: multistart
  seed: 1                  # a new seed (seed 0: the first round)
  multistart: {samples: 4096, starts: 32, spacing: 0.1}
  restarts: 1
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}   # Eq. 13
  constraints: paper
  bounds:
    c: [0.1 kN*s/m, 10 kN*s/m]   # c_r tuned with the network

evaluate: []

zip:
  - vehicle.b: [308 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg]
    suspension.network:
      - {name: 67f980f0f667bcd2, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a c\n", port: [a, b]}
      - {name: 2301cbdb4297064a, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 b d\nC1 a c\n", port: [a, b]}
      - {name: 2ea5b4792d01e297, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a d\n", port: [a, b]}
      - {name: 471eecb6a3198d2b, netlist: "R1 a b\nR2 a c\nL1 b c\nC1 a c\n", port: [a, b]}
      - {name: 67f980f0f667bcd2, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a c\n", port: [a, b]}
      - {name: 7a6c3dc25cbf77aa, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 b c\n", port: [a, b]}
      - {name: c1d4eb02010e85fa, netlist: "R1 a b\nR2 a c\nR3 b c\nL1 a c\nC1 a c\n", port: [a, b]}
      - {name: c1f2692a979ecdfa, netlist: "R1 a c\nR2 a d\nR3 c d\nL1 b c\nC1 a d\n", port: [a, b]}
      - {name: e5f56f8906ad1fcc, netlist: "R1 a c\nR2 b d\nR3 c d\nL1 a d\nC1 b c\n", port: [a, b]}
      - {name: e8f27a8414c9e920, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 c d\n", port: [a, b]}
