# Bridge network (a):
# the paper's network (a) with its Table 2 element values, ready to evaluate or optimise.
#
#   suspbench evaluate configs/bridge_a.yaml            # passive vs this strut, RMS + pulse peak-to-peak
#   suspbench optimise configs/bridge_a.yaml            # PSO of C1 L1 R1 R2 R3 (paper Section 3)
#   suspbench optimise configs/bridge_a.yaml --set suspension.network=sp_d --set suspension.values=paper
#                                                       # the same for another of the paper's networks
#
# Interpretations (the paper is silent or ambiguous; each choice is ours):
# - Network topology: Paper Fig. 4a, the L-bridge: L1 is the bridge branch between the two inner nodes. This is the one
#   topology for which the paper's Eqs. 9-10 are exact (checked coefficient by coefficient in the
#   tests).
#   Netlist (port a b): R1 a c; C1 a d; L1 c d; R2 c b; R3 d b   (see `suspbench network show bridge_a`)
# - Table 2 prints C1 in "mF" and L1 in "mH"; they are read literally (1 mF = 1e-3 F, 1 mH = 1e-3 H).
# - The rear strut is the paper's Eq. 6 ("series" layout): k_r || [c_r in series with (b || mechatronic
#   inerter)], with the internal node between c_r and the inerter kept exactly.
# - The vehicle is Table 1 plus Table 5 (lead 5 mm, kt = ke = 0.98); winding R and L are 0 (not given).
name: bridge_a

vehicle: paper

suspension:
  layout: series
  network: bridge_a
  values:              # Table 2, column (a)
    C1: 8 mF
    L1: 18.8 mH
    R1: 2908 ohm
    R2: 2984 ohm
    R3: 2992 ohm

# The optimisation road (Section 3): ISO 8608 class C at 20 km/h.
road:
  model: filtered      # ISO-consistent first-order filtered white noise (not Eq. 17 literally: see 'eq17')
  class: C             # Gd(n0) = 256e-6 m^3 (the class's geometric mean; the paper's 2.56e-4 m^3)
  speed: 20 km/h
  coherence: 0         # left/right tracks independent (the default); the paper says "almost the same"
  rear_delay: wheelbase  # rear wheels see the road (l1 + l2)/u later; the text's "wheelbase" d is the track

# The paper's optimiser (Section 3). It cites Clerc & Kennedy (2002) without values, so the swarm uses
# their constriction values; the bounds are Eq. 16 (0 .. [10 mF, 100 mH, 5000 ohm x 3]).
optimise:
  method: pso
  seed: 0
  pso: {particles: 40, iterations: 100, inertia: 0.7298, d1: 1.49618, d2: 1.49618}
  bounds:
    C1: [0, 10 mF]
    L1: [0, 100 mH]
    R1: [0, 5000 ohm]
    R2: [0, 5000 ohm]
    R3: [0, 5000 ohm]
  constraints: paper   # Eq. 15: every objective term below its passive value

# Evaluation after optimising: Tables 3-4 (random road at 20 m/s), 20 km/h, and the pulse at 20 km/h
# (Table 7). The pulse shape is not in the paper: a 50 mm x 5 m cosine bump is our default.
evaluate:
  - {name: random_20mps, road: {speed: 20 m/s}}
  - {name: random_20kmh, road: {speed: 20 km/h}}
  - {name: pulse_20kmh, pulse: {speed: 20 km/h}}
  # CALIBRATION (not a road property): scale and coherence fitted to Table 3's passive column by
  # `suspbench calibrate configs/paper.yaml --reference paper`; only this evaluation uses them.
  - {name: calibration_random_20mps, road: {speed: 20 m/s, scale: 2.30622, coherence: 0.99619}}
