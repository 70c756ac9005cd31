# The third route: multistart local search on the networks where PSO and DE still disagree
# after two recheck rounds, in the same cell (series layout, Eq. 15, c_r tuned with the network).
# No swarm and no population: a scrambled Sobol design of 1024 points, then a local search from each of the
# 16 best design points that lie 10 % of the cube's diagonal apart (suspbench.optimise.multistart).
# Results in results/search_multistart/; SEARCH.md's "Third route" table says, for each disagreement,
# which of the two routes it confirms (`report search --third DIR`). The list: every network of that cell
# that the crosscheck counts as a disagreement in the merged results of the first pass and both rechecks
# (tests/test_search_results.py checks that the list below is still that one):
#
#   python -c "from suspbench.report.search_crosscheck import disagreeing; \
#              print(disagreeing(['results/search', 'results/search_recheck', 'results/search_recheck2'], \
#                                ['results/search_de', 'results/search_de_recheck', \
#                                 'results/search_de_recheck2']))"   # 18 (b, network) pairs
#
#   make search        # the first pass, the rechecks, the third route, then SEARCH.md
name: search_multistart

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
  seed: 0
  multistart: {samples: 1024, starts: 16, spacing: 0.1}
  restarts: 1
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}   # Eq. 13
  constraints: paper
  bounds:
    c: [0.1 kN*s/m, 10 kN*s/m]   # c_r tuned with the network

evaluate: []

zip:
  - vehicle.b: [308 kg, 308 kg, 308 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg,
                    30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg]
    suspension.network:
      - {name: 0adb367e66fb5e22, netlist: "R1 a b\nR2 a c\nR3 a d\nL1 b c\nC1 c d\n", port: [a, b]}
      - {name: 64cafeede5d4a393, netlist: "R1 a c\nR2 b c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: 67f980f0f667bcd2, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a c\n", port: [a, b]}
      - {name: 0e7a6aada04f2f80, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 a c\nC1 c d\n", port: [a, b]}
      - {name: 2301cbdb4297064a, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 b d\nC1 a c\n", port: [a, b]}
      - {name: 2ea5b4792d01e297, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a d\n", port: [a, b]}
      - {name: 467b86887669ac14, netlist: "R1 a c\nR2 b d\nR3 c d\nL1 a d\nC1 a c\n", port: [a, b]}
      - {name: 471eecb6a3198d2b, netlist: "R1 a b\nR2 a c\nL1 b c\nC1 a c\n", port: [a, b]}
      - {name: 5bb394defaa80979, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 a c\nC1 c d\n", port: [a, b]}
      - {name: 64cafeede5d4a393, netlist: "R1 a c\nR2 b c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: 67f980f0f667bcd2, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a c\n", port: [a, b]}
      - {name: 6bf1bbd529a4cd45, netlist: "R1 a b\nR2 a c\nL1 b d\nC1 c d\n", port: [a, b]}
      - {name: 7a6c3dc25cbf77aa, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 b c\n", port: [a, b]}
      - {name: 7e4d50c90f9028a3, netlist: "R1 a c\nR2 b c\nL1 a c\nC1 a c\n", port: [a, b]}
      - {name: c1d4eb02010e85fa, netlist: "R1 a b\nR2 a c\nR3 b c\nL1 a c\nC1 a c\n", port: [a, b]}
      - {name: c1f2692a979ecdfa, netlist: "R1 a c\nR2 a d\nR3 c d\nL1 b c\nC1 a d\n", port: [a, b]}
      - {name: e5f56f8906ad1fcc, netlist: "R1 a c\nR2 b d\nR3 c d\nL1 a d\nC1 b c\n", port: [a, b]}
      - {name: e8f27a8414c9e920, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 c d\n", port: [a, b]}
