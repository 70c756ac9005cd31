# A second look at the networks on which the two routes of the structure search disagree, in
# the cell where they disagree most: series layout, Eq. 15, c_r tuned with the network. Same problem as
# configs/search_de.yaml there, from a new seed and at a larger budget (results/search_de_recheck/). The report
# merges it with results/search_de/ (`--recheck` / `--crosscheck`) and the ranking keeps each network's best
# run (report/ranking.py), so this can only lower an objective that is too high. The list: every
# network of that cell that the crosscheck counts as a disagreement (both feasible with
# |f DE - f PSO| > 1e-3, or feasible by one route only) in the results of configs/search.yaml and
# configs/search_de.yaml alone (the first pass; committed at 4d13472; tests/test_search_results.py
# checks that the list below is still that one):
#
#   python -c "from suspbench.report.search_crosscheck import disagreeing; \
#              print(disagreeing('results/search', 'results/search_de'))"      # 63 (b, network) pairs
#
#   make search        # runs configs/search.yaml, search_de.yaml, then these two rechecks, then SEARCH.md
# DE: 2 restarts of 20 x d x 300 generations (the first pass: 1).
name: search_de_recheck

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
  method: de
  seed: 1
  de: {popsize: 20, maxiter: 300, tol: 0}
  restarts: 2
  polish: false
  objective:
    terms: {body_acc: 1, sws_lr: 1, dtl_lr: 1, sws_rr: 1, dtl_rr: 1}   # Eq. 13
  constraints: paper
  bounds:
    c: [0.1 kN*s/m, 10 kN*s/m]   # c_r tuned with the network

evaluate: []

zip:
  - vehicle.b: [308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg,
                    308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 308 kg, 30 kg,
                    30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg,
                    30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg,
                    30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg, 30 kg,
                    30 kg, 30 kg, 30 kg]
    suspension.network:
      - {name: 0adb367e66fb5e22, netlist: "R1 a b\nR2 a c\nR3 a d\nL1 b c\nC1 c d\n", port: [a, b]}
      - {name: 0e7a6aada04f2f80, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 a c\nC1 c d\n", port: [a, b]}
      - {name: 2ea5b4792d01e297, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a d\n", port: [a, b]}
      - {name: 471eecb6a3198d2b, netlist: "R1 a b\nR2 a c\nL1 b c\nC1 a c\n", port: [a, b]}
      - {name: 5b37b04259e0ce46, netlist: "R1 a b\nR2 a c\nR3 b c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: 64cafeede5d4a393, netlist: "R1 a c\nR2 b c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: 66876b5ceb4e55f3, netlist: "R1 a c\nR2 b d\nL1 c d\nC1 a c\n", port: [a, b]}
      - {name: 67f980f0f667bcd2, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a c\n", port: [a, b]}
      - {name: 6bf1bbd529a4cd45, netlist: "R1 a b\nR2 a c\nL1 b d\nC1 c d\n", port: [a, b]}
      - {name: 7ee22a5afe9be7b7, netlist: "R1 a b\nR2 a c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: 81aa0d07e0c69771, netlist: "R1 a c\nR2 a d\nL1 b c\nC1 c d\n", port: [a, b]}
      - {name: 892229d6a397aa4c, netlist: "R1 a c\nR2 b c\nL1 a b\nC1 a c\n", port: [a, b]}
      - {name: 937d10140349d1a8, netlist: "R1 a c\nL1 b c\nC1 b c\n", port: [a, b]}
      - {name: 993c8d5a031a4b14, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 a b\nC1 c d\n", port: [a, b]}
      - {name: a1cf620bf1df4a71, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c e\nC1 d e\n", port: [a, b]}
      - {name: a4fd4105de09c460, netlist: "R1 a c\nR2 a d\nR3 c d\nL1 b c\nC1 b d\n", port: [a, b]}
      - {name: bfbac06e8bb1aab5, netlist: "R1 a c\nR2 b d\nL1 a d\nC1 c d\n", port: [a, b]}
      - {name: c1f2692a979ecdfa, netlist: "R1 a c\nR2 a d\nR3 c d\nL1 b c\nC1 a d\n", port: [a, b]}
      - {name: c5613b2d06a6f970, netlist: "R1 a c\nL1 b c\nC1 a c\n", port: [a, b]}
      - {name: e2cac04d955680da, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 b d\nC1 c d\n", port: [a, b]}
      - {name: e8f27a8414c9e920, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 c d\n", port: [a, b]}
      - {name: fac7385dbc4cad54, netlist: "R1 a c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: ff701b19a40e393a, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 b c\nC1 c d\n", port: [a, b]}
      - {name: 0adb367e66fb5e22, netlist: "R1 a b\nR2 a c\nR3 a d\nL1 b c\nC1 c d\n", port: [a, b]}
      - {name: 0e7a6aada04f2f80, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 a c\nC1 c d\n", port: [a, b]}
      - {name: 13fdec1c66e3aa4d, netlist: "R1 a c\nR2 b c\nL1 a d\nC1 c d\n", port: [a, b]}
      - {name: 21d7a2ea11f9284a, netlist: "R1 a c\nR2 a d\nL1 b c\nC1 b d\n", port: [a, b]}
      - {name: 2301cbdb4297064a, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 b d\nC1 a c\n", port: [a, b]}
      - {name: 29ca44713852d333, netlist: "R1 a c\nL1 a b\nC1 b c\n", port: [a, b]}
      - {name: 2ea5b4792d01e297, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a d\n", port: [a, b]}
      - {name: 35330feb61dd4645, netlist: "R1 a b\nR2 a c\nR3 a d\nL1 c d\nC1 b d\n", port: [a, b]}
      - {name: 467b86887669ac14, netlist: "R1 a c\nR2 b d\nR3 c d\nL1 a d\nC1 a c\n", port: [a, b]}
      - {name: 471eecb6a3198d2b, netlist: "R1 a b\nR2 a c\nL1 b c\nC1 a c\n", port: [a, b]}
      - {name: 5b37b04259e0ce46, netlist: "R1 a b\nR2 a c\nR3 b c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: 5bb394defaa80979, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 a c\nC1 c d\n", port: [a, b]}
      - {name: 60d80cbed23eb809, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 a d\nC1 c d\n", port: [a, b]}
      - {name: 64cafeede5d4a393, netlist: "R1 a c\nR2 b c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: 67f980f0f667bcd2, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 c d\nC1 a c\n", port: [a, b]}
      - {name: 6bf1bbd529a4cd45, netlist: "R1 a b\nR2 a c\nL1 b d\nC1 c d\n", port: [a, b]}
      - {name: 7a6c3dc25cbf77aa, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 b c\n", port: [a, b]}
      - {name: 7e4d50c90f9028a3, netlist: "R1 a c\nR2 b c\nL1 a c\nC1 a c\n", port: [a, b]}
      - {name: 7ee22a5afe9be7b7, netlist: "R1 a b\nR2 a c\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: 81aa0d07e0c69771, netlist: "R1 a c\nR2 a d\nL1 b c\nC1 c d\n", port: [a, b]}
      - {name: 892229d6a397aa4c, netlist: "R1 a c\nR2 b c\nL1 a b\nC1 a c\n", port: [a, b]}
      - {name: 937d10140349d1a8, netlist: "R1 a c\nL1 b c\nC1 b c\n", port: [a, b]}
      - {name: 993c8d5a031a4b14, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 a b\nC1 c d\n", port: [a, b]}
      - {name: 9cfccaa984cf33fe, netlist: "R1 a c\nL1 b d\nC1 c d\n", port: [a, b]}
      - {name: ac8459d506962a00, netlist: "R1 a c\nR2 a d\nR3 b e\nL1 c e\nC1 d e\n", port: [a, b]}
      - {name: b76f662b871f497c, netlist: "R1 a b\nL1 a c\nC1 b c\n", port: [a, b]}
      - {name: bfbac06e8bb1aab5, netlist: "R1 a c\nR2 b d\nL1 a d\nC1 c d\n", port: [a, b]}
      - {name: c1d4eb02010e85fa, netlist: "R1 a b\nR2 a c\nR3 b c\nL1 a c\nC1 a c\n", port: [a, b]}
      - {name: c1f2692a979ecdfa, netlist: "R1 a c\nR2 a d\nR3 c d\nL1 b c\nC1 a d\n", port: [a, b]}
      - {name: c5613b2d06a6f970, netlist: "R1 a c\nL1 b c\nC1 a c\n", port: [a, b]}
      - {name: d0e139a7c4d81c17, netlist: "R1 a c\nR2 a d\nR3 c d\nL1 a c\nC1 b d\n", port: [a, b]}
      - {name: dea2241fe38bdb73, netlist: "R1 a b\nR2 a c\nR3 b d\nL1 a d\nC1 c d\n", port: [a, b]}
      - {name: e2cac04d955680da, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 b d\nC1 c d\n", port: [a, b]}
      - {name: e5f56f8906ad1fcc, netlist: "R1 a c\nR2 b d\nR3 c d\nL1 a d\nC1 b c\n", port: [a, b]}
      - {name: e8f27a8414c9e920, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 c d\n", port: [a, b]}
      - {name: ea34551e4e22b065, netlist: "R1 a c\nR2 b d\nR3 c d\nL1 a c\nC1 b d\n", port: [a, b]}
      - {name: ee8096fc6c2a05cc, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 a c\n", port: [a, b]}
      - {name: f04e5083e5bdcc0c, netlist: "R1 a c\nR2 b d\nL1 a c\nC1 c d\n", port: [a, b]}
      - {name: fa0c738d0dad652b, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 c d\nC1 a d\n", port: [a, b]}
      - {name: ff701b19a40e393a, netlist: "R1 a c\nR2 a d\nR3 b c\nL1 b c\nC1 c d\n", port: [a, b]}
